/* The closed-loop equations, written once over a number type (SPEC sections 1-3).
 *
 * Included by law.c (NUM = double: the controller and the plant that the FMUs run) and
 * by reach_law.c (NUM = interval: natural extension; NUM = interval forward-AD value:
 * the Jacobian of the mean-value form). The includer defines NUM, LAW(name) (a name
 * suffix), LAW_OUT (the output struct, fields as below) and the operations:
 *   ADD SUB MUL DIV NEG SQR SQRT SIN COS TAN ATAN      on NUM
 *   RECIP(b) DIVR(a, b, rb)  a / b given rb = RECIP(b) (which a type may ignore)
 *   KON(c)            a double constant as NUM
 *   KSIN(c) KCOS(c)   sin/cos of a double constant, as NUM
 *   ATAN2(y, x)       angle of (x, y)
 *   E_VT(thT, dy, dx, d)  wrap(thT - atan2(dy, dx)) (0 at d = 0 for doubles)
 *   WRAP(a)           wrap an angle to (-pi, pi]
 *   CLIP(a, lo, hi)   with a derivative in [0, 1] where it straddles a limit
 *   CLIPR(a, lo, hi, k)  the controller's clips (k = 2: speed, 3: curvature), which the
 *                     reachability may relax like REG where they straddle a limit
 *   CLIP_IN(a, lo, hi) the plant's clip of a command from this controller: the identity on
 *                     every value the controller can send (only doubles clip for real)
 *   SINC(a)           sin(a)/a
 *   FLOOR_COS(a)      keep |cos e_theta| away from 0 (doubles); identity otherwise
 *   RECIP_SIN(s)      the literal 1/sin guard (doubles), plain 1/s otherwise
 *   REG(s, e2, k)     k = 0: s / (s^2 + e2) (the regularised 1/sin), k = 1: s^2 / (s^2 + e2);
 *                     the reachability may replace them by a linear relaxation with a
 *                     bounded error (described by rx, which the law passes through)
 *   SIN2_VT(a, d2)    a^2 / d2 = sin^2 e_VT (0 at d = 0 for doubles)
 * With LAW_DYNAMICS_ONLY defined, the outputs that the closed-loop map does not need
 * (d, e_VT, e_x, e_y, V_L, gamma) are set to 0 instead of computed (the AD instantiations).
 */

/* Errors, Lyapunov function and controls of one evaluation of the law at pose
 * (x, y, th) for target t.
 *
 * Eqs. 3, 5-8 are evaluated through exact identities that let each variable appear as
 * few times as possible (interval evaluation then loses little to dependency):
 *   a = d sin e_VT = sin(th_T) dx - cos(th_T) dy,  b = d cos e_VT = -x^P   (linear)
 *   sin^2 e_VT = a^2 / d^2,  e_y / cos e_th = tan(e_th) b - a
 *   s g = s^2 / (s^2 + eps^2) = 1 - eps^2 / (s^2 + eps^2)
 * so that, for example, Eq. 8 becomes
 *   c_c = tan(e_th) (K_th + K_d b / K_o) - a (K_d + K_l) / K_o + K_VT (a/d)^2 g / cos e_th
 *         + c_T [1 / cos e_th + K_l a b g / (K_o cos e_th)]. */
static void LAW(control)(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                         NUM x, NUM y, NUM th, LAW_OUT *o, const void *rx)
{
    (void)rx;
    const NUM dx = SUB(KON(t->x), x);
    const NUM dy = SUB(KON(t->y), y);
    const NUM d2 = ADD(SQR(dx), SQR(dy));
    const NUM a = SUB(MUL(KSIN(t->th), dx), MUL(KCOS(t->th), dy)); /* d sin e_VT */
    const NUM b = ADD(MUL(KCOS(t->th), dx), MUL(KSIN(t->th), dy)); /* d cos e_VT */
#ifndef LAW_DYNAMICS_ONLY
    const NUM d = SQRT(d2);
    const NUM cth = COS(th), sth = SIN(th);
    o->d = d;
    o->e_VT = E_VT(t->th, dy, dx, d);
    o->e_x = ADD(MUL(cth, dx), MUL(sth, dy));
    o->e_y = SUB(MUL(cth, dy), MUL(sth, dx));
#else
    o->d = o->e_VT = o->e_x = o->e_y = KON(0.0);
#endif
    o->e_th = WRAP(SUB(KON(t->th), th));
    o->xP = NEG(b);

    const NUM s = SIN(o->e_th);
    const NUM ce = COS(o->e_th); /* once: co, V_L and Eq. 5 need it */
    const NUM co = FLOOR_COS(ce);
    /* 1 / co, shared by the quotients by co below: the second-order AD builds their
     * derivatives from it (once instead of per quotient); the other types divide */
    const NUM rco = RECIP(co);
    const NUM ta = DIVR(s, co, rco); /* tan e_th (the floored cos for doubles) */
    const NUM sv2 = SIN2_VT(a, d2);
    const double Kd = g->K_d, Kl = g->K_l, Ko = g->K_o, Kth = g->K_th, KVT = g->K_VT;
    const double e2 = g->eps * g->eps;

#ifndef LAW_DYNAMICS_ONLY
    o->V_L = ADD(ADD(MUL(KON(0.5 * Kd), d2), MUL(KON(0.5 * Kl), SQR(a))),
                 MUL(KON(Ko), SUB(KON(1.0), ce)));
#else
    o->V_L = KON(0.0);
#endif

    /* gs: the regularised 1/sin(e_th) = s / (s^2 + eps^2), or the literal 1/s; sg = s gs */
    const NUM gs = g->literal ? RECIP_SIN(s) : REG(s, e2, 0);
    const NUM sg = g->literal ? MUL(s, gs) : REG(s, e2, 1);

    /* Eq. 8 */
    NUM c_c = MUL(ta, ADD(KON(Kth), MUL(KON(Kd / Ko), b)));
    c_c = SUB(c_c, MUL(KON((Kd + Kl) / Ko), a));
    c_c = ADD(c_c, DIVR(MUL(MUL(KON(KVT), sv2), gs), co, rco));
    if (t->c_T != 0.0) {
        const NUM cT = KON(t->c_T);
        c_c = ADD(c_c, DIVR(cT, co, rco));
        c_c = ADD(c_c, DIVR(MUL(MUL(KON(Kl / Ko), MUL(cT, MUL(a, b))), gs), co, rco));
    }
    o->c_c = c_c;

    /* Eq. 7, closed form: B = [K_d b + K_o K_th s^2 + K_o K_VT sin^2(e_VT) s g
     *                         + K_o c_T s + K_l c_T a b s g] / cos e_th */
    NUM num = MUL(KON(Kd), b);
    num = ADD(num, MUL(KON(Ko * Kth), SQR(s)));
    num = ADD(num, MUL(KON(Ko * KVT), MUL(sv2, sg)));
    if (t->c_T != 0.0) {
        const NUM cT = KON(t->c_T);
        num = ADD(num, MUL(KON(Ko), MUL(cT, s)));
        num = ADD(num, MUL(KON(Kl), MUL(cT, MUL(MUL(a, b), sg))));
    }
    o->B = DIVR(num, co, rco);

    /* Eqs. 5-6 */
    o->V_raw = ADD(MUL(KON(t->V_T), ce), MUL(KON(g->K_x), o->B));
    o->V = CLIPR(o->V_raw, 0.0, lim->V_max, 2);
    const double c_max = tan(lim->gamma_max) / lim->l_b;
    o->tg = MUL(KON(lim->l_b), CLIPR(c_c, -c_max, c_max, 3)); /* tan(gamma) */
#ifndef LAW_DYNAMICS_ONLY
    o->gamma = ATAN(o->tg);
#else
    o->gamma = KON(0.0); /* the arc takes tg */
#endif
}

/* The plant over one sample of length h (SPEC section 1): V and tg = tan(gamma) held (and
 * clipped to the limits), a constant derivative disturbance (w1, w2, w3); the exact arc.
 * Taking tan(gamma) rather than gamma spares the interval versions tan(atan(.)). */
static void LAW(arc)(const nsb_limits *lim, NUM *x, NUM *y, NUM *th, NUM V, NUM tg,
                     NUM w1, NUM w2, NUM w3, double h)
{
    const double tg_max = tan(lim->gamma_max);
    const NUM Vc = CLIP_IN(V, 0.0, lim->V_max);
    const NUM gc = CLIP_IN(tg, -tg_max, tg_max);
    const NUM om = ADD(DIV(MUL(Vc, gc), KON(lim->l_b)), w3);
    const NUM half = MUL(om, KON(0.5 * h));
    const NUM s = SINC(half);
    const NUM thm = ADD(*th, half);
    const NUM H = KON(h);
    *x = ADD(*x, MUL(H, ADD(MUL(MUL(Vc, COS(thm)), s), w1)));
    *y = ADD(*y, MUL(H, ADD(MUL(MUL(Vc, SIN(thm)), s), w2)));
    *th = ADD(*th, MUL(om, H));
}
