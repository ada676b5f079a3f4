/* The limit-cycle avoidance law (avoid.h) over a number type, included like law.inc (same
 * macros; also HEADING_ERR(cross, dot), the angle of the vector (dot, cross): atan2 for
 * doubles, the atan of the ratio where dot > 0 for the monitor). Returns tan(gamma),
 * clipped to the steering limit, at the seen pose (x, y, th).
 *
 * With the field vector f = (fu, fv) in the obstacle frame and rel = th - phi, the heading
 * error is the angle from (cos rel, sin rel) to f: atan2(cos rel fv - sin rel fu,
 * cos rel fu + sin rel fv); written this way it never wraps while |e| < pi/2. */
static NUM LAW(avoid_tg)(const nsb_orbit *o, const nsb_limits *lim, NUM x, NUM y, NUM th)
{
    const NUM dx = SUB(x, KON(o->cx));
    const NUM dy = SUB(y, KON(o->cy));
    const NUM un = MUL(ADD(MUL(KON(o->cphi), dx), MUL(KON(o->sphi), dy)), KON(o->ia));
    const NUM vn = MUL(SUB(MUL(KON(o->cphi), dy), MUL(KON(o->sphi), dx)), KON(o->ib));
    const NUM g = MUL(KON(o->mu), SUB(KON(1.0), ADD(SQR(un), SQR(vn))));
    const double dir = (double)o->dir;
    const NUM fu = MUL(KON(o->a), ADD(MUL(KON(-dir), vn), MUL(g, un)));
    const NUM fv = MUL(KON(o->b), ADD(MUL(KON(dir), un), MUL(g, vn)));
    const NUM rel = SUB(th, KON(o->phi));
    const NUM c = COS(rel), s = SIN(rel);
    const NUM e = HEADING_ERR(SUB(MUL(c, fv), MUL(s, fu)), ADD(MUL(c, fu), MUL(s, fv)));
    const double tg_max = tan(lim->gamma_max);
    return CLIP(MUL(KON(lim->l_b * o->K_h / o->V), e), -tg_max, tg_max);
}
