#pragma once
// Private to the batch functions: the chunked OpenMP loop they all run.
#include <algorithm>
#include <exception>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fgrasp/batch.hpp"

namespace fgrasp::detail {

/// body(i) for every i in [0, n) on `threads` OpenMP threads (<= 0: OpenMP's default), in chunks
/// of `chunk` items with a call of `poll` (from the calling thread, with the items done) after
/// each; OpenMP hands out `grain` items at a time. The items must be independent, so that the
/// schedule cannot change any result. The first exception a body throws is rethrown after its
/// chunk. Returns false if `poll` asked to stop.
template <class Body>
bool parallel_chunks(Index n, Index chunk, int threads, int grain, const InterruptPoll& poll,
                     const Body& body) {
#ifdef _OPENMP
  const int team = threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
#endif
  chunk = std::max<Index>(1, chunk);
  for (Index begin = 0; begin < n; begin += chunk) {
    const Index end = std::min(n, begin + chunk);
    std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, grain) num_threads(team)
    for (Index i = begin; i < end; ++i) {
      try {
        body(i);
      } catch (...) {
#pragma omp critical(fgrasp_parallel_error)
        if (!error) error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
    if (poll && poll(end)) return false;
  }
  return true;
}

}  // namespace fgrasp::detail
