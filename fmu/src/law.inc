/* The closed-loop equations, written once over a number type (SPEC sections 1-3).
 *
 * Included by law.c (NUM = double: the controller and the plant that the FMUs run) and
 * by reach_law.c (NUM = interval: natural extension; NUM = interval forward-AD value:
 * the Jacobian of the mean-value form). The includer defines NUM, LAW(name) (a name
 * suffix), LAW_OUT (the output struct, fields as below) and the operations:
 *   ADD SUB MUL DIV NEG SQR SQRT SIN COS TAN ATAN      on NUM
 *   KON(c)            a double constant as NUM
 *   KSIN(c) KCOS(c)   sin/cos of a double constant, as NUM
 *   ATAN2(y, x)       angle of (x, y)
 *   E_VT(thT, dy, dx, d)  wrap(thT - atan2(dy, dx)) (0 at d = 0 for doubles)
 *   WRAP(a)           wrap an angle to (-pi, pi]
 *   CLIP(a, lo, hi)   with a derivative in [0, 1] where it straddles a limit
 *   SINC(a)           sin(a)/a
 *   FLOOR_COS(a)      keep |cos e_theta| away from 0 (doubles); identity otherwise
 *   RECIP_SIN(s)      the literal 1/sin guard (doubles), plain 1/s otherwise
 */

/* Errors, Lyapunov function and controls of one evaluation of the law at pose
 * (x, y, th) for target t. */
static void LAW(control)(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                         NUM x, NUM y, NUM th, LAW_OUT *o)
{
    const NUM dx = SUB(KON(t->x), x);
    const NUM dy = SUB(KON(t->y), y);
    const NUM d2 = ADD(SQR(dx), SQR(dy));
    const NUM d = SQRT(d2);
    const NUM cth = COS(th), sth = SIN(th);
    o->d = d;
    o->e_VT = E_VT(t->th, dy, dx, d);
    o->e_th = WRAP(SUB(KON(t->th), th));
    o->e_x = ADD(MUL(cth, dx), MUL(sth, dy));
    o->e_y = SUB(MUL(cth, dy), MUL(sth, dx));
    o->xP = NEG(ADD(MUL(KCOS(t->th), dx), MUL(KSIN(t->th), dy)));

    const NUM s = SIN(o->e_th);
    const NUM co = FLOOR_COS(COS(o->e_th));
    const NUM sv = SIN(o->e_VT), cv = COS(o->e_VT);
    const NUM sv2 = SQR(sv);
    const NUM Kd = KON(g->K_d), Kl = KON(g->K_l), Ko = KON(g->K_o);
    const NUM Kth = KON(g->K_th), KVT = KON(g->K_VT), cT = KON(t->c_T);

    o->V_L = ADD(MUL(MUL(KON(0.5), d2), ADD(Kd, MUL(Kl, sv2))),
                 MUL(Ko, SUB(KON(1.0), COS(o->e_th))));

    /* gs: the regularised 1/sin(e_th) = s / (s^2 + eps^2), or the literal 1/s */
    const NUM gs = g->literal ? RECIP_SIN(s)
                              : DIV(s, ADD(SQR(s), KON(g->eps * g->eps)));
    const NUM sg = MUL(s, gs);
    const NUM svcv = MUL(sv, cv);

    /* Eq. 8 */
    NUM c_c = DIV(cT, co);
    c_c = ADD(c_c, DIV(MUL(MUL(MUL(Kl, d2), MUL(cT, svcv)), gs), MUL(Ko, co)));
    c_c = ADD(c_c, MUL(Kth, DIV(s, co)));
    c_c = ADD(c_c, DIV(SUB(MUL(Kd, o->e_y), MUL(MUL(Kl, d), MUL(sv, co))), MUL(Ko, co)));
    c_c = ADD(c_c, DIV(MUL(MUL(KVT, sv2), gs), co));
    o->c_c = c_c;

    /* Eq. 7, closed form */
    NUM num = MUL(MUL(Kd, d), cv);
    num = ADD(num, MUL(MUL(Ko, Kth), SQR(s)));
    num = ADD(num, MUL(MUL(Ko, KVT), MUL(sv2, sg)));
    num = ADD(num, MUL(MUL(Ko, cT), s));
    num = ADD(num, MUL(MUL(MUL(Kl, cT), d2), MUL(svcv, sg)));
    o->B = DIV(num, co);

    /* Eqs. 5-6 */
    o->V_raw = ADD(MUL(KON(t->V_T), COS(o->e_th)), MUL(KON(g->K_x), o->B));
    o->V = CLIP(o->V_raw, 0.0, lim->V_max);
    const double c_max = tan(lim->gamma_max) / lim->l_b;
    o->gamma = ATAN(MUL(KON(lim->l_b), CLIP(c_c, -c_max, c_max)));
}

/* The plant over one sample of length h (SPEC section 1): V and gamma held (and clipped
 * to the limits), a constant derivative disturbance (w1, w2, w3); the exact arc. */
static void LAW(arc)(const nsb_limits *lim, NUM *x, NUM *y, NUM *th, NUM V, NUM gamma,
                     NUM w1, NUM w2, NUM w3, double h)
{
    const NUM Vc = CLIP(V, 0.0, lim->V_max);
    const NUM gc = CLIP(gamma, -lim->gamma_max, lim->gamma_max);
    const NUM om = ADD(DIV(MUL(Vc, TAN(gc)), KON(lim->l_b)), w3);
    const NUM half = MUL(om, KON(0.5 * h));
    const NUM s = SINC(half);
    const NUM thm = ADD(*th, half);
    const NUM H = KON(h);
    *x = ADD(*x, MUL(H, ADD(MUL(MUL(Vc, COS(thm)), s), w1)));
    *y = ADD(*y, MUL(H, ADD(MUL(MUL(Vc, SIN(thm)), s), w2)));
    *th = ADD(*th, MUL(om, H));
}
