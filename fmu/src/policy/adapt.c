#include "adapt.h"

#include <math.h>
#include <stddef.h>

#include "assign.h"
#include "nsb_math.h"
#include "plant.h"

static double cross3(nsb_pt o, nsb_pt a, nsb_pt b)
{
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

double nsb_theta_R(const nsb_pt *hull, int n, nsb_pt C0, nsb_pt Cf, nsb_pt I2,
                   const nsb_pt *border, int nb, int closed)
{
    /* I1: crossings of hull edges and border segments; the one nearest the line C0 Cf */
    const double lx = Cf.x - C0.x, ly = Cf.y - C0.y, L = hypot(lx, ly);
    double best = INFINITY;
    nsb_pt I1 = I2;
    const int segs = closed ? nb : nb - 1;
    for (int k = 0; k < segs; k++) {
        const nsb_pt c = border[k], d = border[(k + 1) % nb];
        for (int i = 0; i < n; i++) {
            nsb_pt p, q;
            if (geo_seg_dist(hull[i], hull[(i + 1) % n], c, d, &p, &q) == 0.0) {
                const double dist = L > 0.0 ? fabs(cross3(C0, Cf, p)) / L
                                            : hypot(p.x - C0.x, p.y - C0.y);
                if (dist < best) {
                    best = dist, I1 = p;
                }
            }
        }
    }
    if (!isfinite(best)) { /* no crossing: the border's point nearest I2 */
        for (int k = 0; k < segs; k++) {
            nsb_pt p, q;
            const double dist = geo_seg_dist(I2, I2, border[k], border[(k + 1) % nb], &p, &q);
            if (dist < best) {
                best = dist, I1 = q;
            }
        }
    }
    const double v2x = I2.x - C0.x, v2y = I2.y - C0.y, v1x = I1.x - C0.x, v1y = I1.y - C0.y;
    return atan2(v2x * v1y - v2y * v1x, v2x * v1x + v2y * v1y);
}

void nsb_gain_table(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                    const nsb_pose *start, double dt, int steps, const double *K, int m,
                    double K_nom, double *rotation)
{
    double ref = 0.0;
    for (int j = -1; j < m; j++) {
        nsb_gains gk = *g;
        gk.K_th = j < 0 ? K_nom : K[j];
        nsb_pose p = *start;
        nsb_nav nav = {t, 1, gk, *lim, 0};
        nsb_control_out o;
        for (int k = 0; k < steps; k++) {
            if (nsb_nav_sample(&nav, &p, &o)) {
                break;
            }
            nsb_plant_step(lim, &p, o.V, o.gamma, NULL, dt, NULL, NULL);
        }
        const double phi = atan2(p.y - start->y, p.x - start->x);
        if (j < 0) {
            ref = phi;
        } else {
            rotation[j] = nsb_wrap(phi - ref);
        }
    }
}

void nsb_gain_grid(double K_nom, double *K, int m)
{
    for (int j = 0; j < m; j++) {
        K[j] = K_nom * pow(100.0, (double)j / (m - 1)) / 10.0;
    }
}

int nsb_gain_candidates(const double *K, const double *rotation, int m, double K_nom,
                        double theta_R, double margin, int *idx, int max)
{
    int n = 0;
    int used[NSB_GAIN_TABLE * 4] = {0};
    while (n < max) {
        int best = -1;
        for (int j = 0; j < m; j++) {
            const int ok = !used[j] && K[j] > 0.0 && rotation[j] * theta_R > 0.0 &&
                           fabs(rotation[j]) >= fabs(theta_R) + margin;
            if (ok && (best < 0 || fabs(K[j] - K_nom) < fabs(K[best] - K_nom))) {
                best = j;
            }
        }
        if (best < 0) {
            break;
        }
        used[best] = 1;
        idx[n++] = best;
    }
    return n;
}
