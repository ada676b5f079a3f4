/* Compile-time sizes of the fixed FMI slots. The single source of truth:
 * fmu/gen_fmu.py parses these defines to lay out modelDescription.xml, and the
 * C API reports them so Python can check that XML, C and Python agree. */
#ifndef NSB_SIZES_H
#define NSB_SIZES_H

#define NSB_MAX_WP 64   /* waypoint slots wp[0..NSB_MAX_WP-1] */
#define NSB_MAX_GEN 64  /* zonotope generators of the enhanced reachability mode */
#define NSB_MAX_PIECES 16 /* zonotopes the enhanced mode may split its set into */
#define NSB_MAX_HULL 32 /* vertices of the reported reachable-space hull hull[0..31] */
#define NSB_MAX_OBS 16  /* obstacle input slots obs[0..15] */
#define NSB_OBS_PATH 12 /* points of each obstacle's path ahead obs[j].path[0..11] */
#define NSB_MAX_BND 32  /* points of each road-boundary input polyline bnd_left/right[0..31] */
#define NSB_MAX_BOX 32  /* vertices of the junction-box input polygon box[0..31] */

#endif
