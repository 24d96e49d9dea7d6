// fgrasp_bench: microseconds per grasp of the quality batch on seeded random grasps from D(2).
//
//   fgrasp_bench [--grasps N] [--mu MU] [--threads T] [--seed S] [--contacts M] [--edges L]
//
// Prints one line per measurement: the grasp mix, threads, us per grasp and facets per hull.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fgrasp/batch.hpp"
#include "fgrasp/quality.hpp"
#include "fgrasp/sampling.hpp"

using namespace fgrasp;

namespace {
struct Args {
  Index grasps = 2000;
  double mu = 0.6;
  int threads = 1;
  std::uint64_t seed = 0;
  int contacts = 3;
  int edges = 8;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "fgrasp_bench: %s\nusage: fgrasp_bench [--grasps N] [--mu MU] [--threads T] "
               "[--seed S] [--contacts M] [--edges L]\n",
               why);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string key = argv[i];
    if (i + 1 >= argc) usage(("missing value for " + key).c_str());
    const char* value = argv[++i];
    char* end = nullptr;
    if (key == "--grasps") a.grasps = std::strtoll(value, &end, 10);
    else if (key == "--mu") a.mu = std::strtod(value, &end);
    else if (key == "--threads") a.threads = static_cast<int>(std::strtol(value, &end, 10));
    else if (key == "--seed") a.seed = std::strtoull(value, &end, 10);
    else if (key == "--contacts") a.contacts = static_cast<int>(std::strtol(value, &end, 10));
    else if (key == "--edges") a.edges = static_cast<int>(std::strtol(value, &end, 10));
    else usage(("unknown option " + key).c_str());
    if (!end || *end) usage(("bad value for " + key).c_str());
  }
  if (a.grasps < 1 || a.threads < 1 || a.contacts < 1 || a.edges < 3 || !(a.mu >= 0))
    usage("values out of range");
  return a;
}
}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  MatrixRM contacts, normals;
  sample_generic(a.grasps, a.contacts, 2.0, NormalLaw::Uniform, a.seed, a.threads, contacts,
                 normals);
  GraspBatchView view;
  view.contacts = contacts.data();
  view.normals = normals.data();
  view.count = a.grasps;
  view.contacts_per_grasp = a.contacts;
  WrenchOptions wrench{a.edges, 1.0};

  // Facets per hull and the share of force-closed grasps, from the qhull reference.
  double facets = 0;
  Index closed = 0;
  for (Index g = 0; g < a.grasps; ++g) {
    const QualityResult r = quality_qhull(wrench_points(view, g, a.mu, wrench));
    facets += r.facets;
    closed += r.force_closed;
  }
  std::printf("grasps %lld  contacts %d  edges %d  mu %.3g  seed %llu  force-closed %.2f %%  "
              "facets/hull %.1f\n",
              static_cast<long long>(a.grasps), a.contacts, a.edges, a.mu,
              static_cast<unsigned long long>(a.seed), 100.0 * closed / a.grasps,
              facets / a.grasps);

  BatchOptions options;
  options.wrench = wrench;
  options.threads = a.threads;
  options.method = Method::Qhull;
  MatrixRM out;
  const auto start = std::chrono::steady_clock::now();
  quality_batch(view, {a.mu}, options, Want::Signed, out);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("method qhull  mix random  want signed  threads %d  %.2f us/grasp\n", a.threads,
              1e6 * seconds / a.grasps);
  return 0;
}
