/* Portable Linux binaries: glibc 2.29 and 2.35 gave pow, log, exp and hypot new symbol
 * versions, so a shared object linked on a newer system needs that glibc to load (RHEL 9,
 * Ubuntu 20.04 and Debian 11 have older ones). Binding these calls to the x86-64 baseline
 * versions (GLIBC_2.2.5: the same functions behind the old error-handling wrapper) keeps
 * the FMUs' binaries loadable on glibc >= 2.17 (tests/test_portable.py reads their dynamic
 * symbol table). Included first by each FMU's single translation unit (all.c), and only
 * in effect where NSB_PORTABLE_GLIBC is defined (the project's CMake build, which links
 * libm): an importer rebuilding the sources with its own tools (fmpy's build, without
 * libm) gets plain references. Other platforms and C libraries are untouched. */
#ifndef NSB_GLIBC_COMPAT_H
#define NSB_GLIBC_COMPAT_H

#if defined(__linux__)
#include <features.h> /* __GLIBC__ on glibc */
#endif

#if defined(NSB_PORTABLE_GLIBC) && defined(__linux__) && defined(__x86_64__) && \
    defined(__GLIBC__)
__asm__(".symver pow,pow@GLIBC_2.2.5");
__asm__(".symver log,log@GLIBC_2.2.5");
__asm__(".symver exp,exp@GLIBC_2.2.5");
__asm__(".symver hypot,hypot@GLIBC_2.2.5");
#endif

#endif
