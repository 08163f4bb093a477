#pragma once
// Thread control. Every parallel loop in dempnm writes each result to its own slot and sums in a fixed
// order, so results are bit-identical whatever the thread count.
#include <omp.h>

namespace dempnm {

inline void set_thread_count(int n) {
    if (n > 0) omp_set_num_threads(n);
}
inline int thread_count() { return omp_get_max_threads(); }

} // namespace dempnm
