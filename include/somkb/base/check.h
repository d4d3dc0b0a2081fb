// SPDX-License-Identifier: BSD-3-Clause
//
// SOMKB_CHECK(cond): an invariant that only a bug can break. On failure it
// prints file:line and the condition, then aborts (as Ceres' CHECK).
#pragma once

#include <cstdio>
#include <cstdlib>

#define SOMKB_CHECK(cond)                                                                   \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "%s:%d: internal error: check failed: %s\n", __FILE__, __LINE__, \
                   #cond);                                                                  \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)
