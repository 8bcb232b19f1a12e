#pragma once
// Private to tuning: Ceres' solver and its Jet type, included once for the Jet paths of the
// ceres method (ceres.cpp) and of the local sensitivities (local.cpp). Ceres' headers raise
// -Wunused-parameter and -Wmaybe-uninitialized under GCC; they are silenced here only.
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <ceres/ceres.h>
#include <ceres/jet.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
