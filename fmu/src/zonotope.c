#include "zonotope.h"

#include <string.h>

void zono_from_box(nsb_zono *z, const nsb_iv box[3])
{
    z->m = 0;
    for (int i = 0; i < 3; i++) {
        z->c[i] = iv_mid(box[i]);
    }
    for (int i = 0; i < 3; i++) {
        double g[3] = {0.0, 0.0, 0.0};
        g[i] = iv_rad(box[i]);
        zono_push(z, g[0], g[1], g[2]);
    }
}

void zono_hull(const nsb_zono *z, nsb_iv out[3])
{
    for (int i = 0; i < 3; i++) {
        double r = 0.0;
        for (int j = 0; j < z->m; j++) {
            r = iv_add_up(r, fabs(z->g[j][i]));
        }
        out[i] = iv_add(iv_pt(z->c[i]), iv(-r, r));
    }
}

int zono_push(nsb_zono *z, double a, double b, double c)
{
    if (a == 0.0 && b == 0.0 && c == 0.0) {
        return 1;
    }
    if (z->m >= NSB_MAX_GEN + 12) {
        return 0;
    }
    z->g[z->m][0] = a;
    z->g[z->m][1] = b;
    z->g[z->m][2] = c;
    z->m++;
    return 1;
}

static double score(const double g[3])
{
    const double a = fabs(g[0]), b = fabs(g[1]), c = fabs(g[2]);
    const double mx = a > b ? (a > c ? a : c) : (b > c ? b : c);
    return a + b + c - mx;
}

void zono_reduce(nsb_zono *z, int max_gen)
{
    if (z->m <= max_gen) {
        return;
    }
    const int keep = max_gen - 3;
    /* partial selection sort of the keep largest scores to the front (m <= 76) */
    double s[NSB_MAX_GEN + 12];
    for (int j = 0; j < z->m; j++) {
        s[j] = score(z->g[j]);
    }
    for (int a = 0; a < keep; a++) {
        int best = a;
        for (int b = a + 1; b < z->m; b++) {
            if (s[b] > s[best]) {
                best = b;
            }
        }
        if (best != a) {
            double t[3];
            memcpy(t, z->g[a], sizeof t);
            memcpy(z->g[a], z->g[best], sizeof t);
            memcpy(z->g[best], t, sizeof t);
            const double ts = s[a];
            s[a] = s[best];
            s[best] = ts;
        }
    }
    double box[3] = {0.0, 0.0, 0.0};
    for (int j = keep; j < z->m; j++) {
        for (int i = 0; i < 3; i++) {
            box[i] = iv_add_up(box[i], fabs(z->g[j][i]));
        }
    }
    z->m = keep;
    zono_push(z, box[0], 0.0, 0.0);
    zono_push(z, 0.0, box[1], 0.0);
    zono_push(z, 0.0, 0.0, box[2]);
}
