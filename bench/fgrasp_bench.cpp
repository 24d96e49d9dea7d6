// fgrasp_bench: microseconds per grasp of the quality batch on seeded random grasps from D(2).
//
//   fgrasp_bench [--grasps N] [--mu MU] [--threads T] [--seed S] [--contacts M] [--edges L]
//                [--method auto|qhull|fast] [--mix random|force-closed|not-force-closed|signed]
//                [--want quality|signed|force_closure]
//
// Prints one line per measurement: the grasp mix, threads, us per grasp and facets per hull.
// The baseline (method qhull) and the candidate (--method) run in the same process on the same
// grasps, with the same want; the ratio is printed. Mixes: random (all grasps), force-closed or
// not-force-closed at mu (by the qhull reference), signed (not force-closed, want signed). The
// want defaults to signed for the signed mix and to quality otherwise.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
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
  std::string method = "auto";
  std::string mix = "random";
  std::string want;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr,
               "fgrasp_bench: %s\nusage: fgrasp_bench [--grasps N] [--mu MU] [--threads T] "
               "[--seed S] [--contacts M] [--edges L] [--method auto|qhull|fast] "
               "[--mix random|force-closed|not-force-closed|signed] "
               "[--want quality|signed|force_closure]\n",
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
    else if (key == "--method") a.method = value;
    else if (key == "--mix") a.mix = value;
    else if (key == "--want") a.want = value;
    else usage(("unknown option " + key).c_str());
    if (end && *end) usage(("bad value for " + key).c_str());
  }
  if (a.grasps < 1 || a.threads < 1 || a.contacts < 1 || a.edges < 3 || !(a.mu >= 0))
    usage("values out of range");
  if (a.method != "auto" && a.method != "qhull" && a.method != "fast") usage("bad --method");
  if (a.mix != "random" && a.mix != "force-closed" && a.mix != "not-force-closed" &&
      a.mix != "signed")
    usage("bad --mix");
  if (a.want.empty()) a.want = a.mix == "signed" ? "signed" : "quality";
  if (a.want != "quality" && a.want != "signed" && a.want != "force_closure") usage("bad --want");
  return a;
}

Method method_of(const std::string& s) {
  return s == "qhull" ? Method::Qhull : s == "fast" ? Method::Fast : Method::Auto;
}
Want want_of(const std::string& s) {
  return s == "signed" ? Want::Signed : s == "force_closure" ? Want::ForceClosure : Want::Quality;
}

double time_batch(const GraspBatchView& view, const Args& a, Method method, Want want, int threads,
                  MatrixRM& out) {
  BatchOptions options;
  options.wrench = WrenchOptions{a.edges, 1.0};
  options.threads = threads;
  options.method = method;
  const auto start = std::chrono::steady_clock::now();
  quality_batch(view, {a.mu}, options, want, out);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const WrenchOptions wrench{a.edges, 1.0};
  const bool filtered = a.mix != "random";
  const bool want_closed = a.mix == "force-closed";

  // Draw grasps and keep those of the requested mix. The cheap fast test preselects; the qhull
  // reference decides (so the mix never depends on the candidate).
  MatrixRM contacts, normals, kept_c, kept_n;
  Index drawn = filtered ? 40 * a.grasps : a.grasps;
  Index kept = 0;
  kept_c.resize(a.grasps, 3 * a.contacts);
  kept_n.resize(a.grasps, 3 * a.contacts);
  for (std::uint64_t round = 0; kept < a.grasps && round < 50; ++round) {
    sample_generic(drawn, a.contacts, 2.0, NormalLaw::Uniform, a.seed + 7919 * round, a.threads,
                   contacts, normals);
    GraspBatchView all;
    all.contacts = contacts.data();
    all.normals = normals.data();
    all.count = drawn;
    all.contacts_per_grasp = a.contacts;
    MatrixRM fc;
    if (filtered) {
      BatchOptions o;
      o.wrench = wrench;
      o.threads = a.threads;
      quality_batch(all, {a.mu}, o, Want::ForceClosure, fc);
    }
    for (Index g = 0; g < drawn && kept < a.grasps; ++g) {
      if (filtered) {
        if ((fc(g, 0) > 0) != want_closed) continue;
        if (quality_qhull(wrench_points(all, g, a.mu, wrench)).force_closed != want_closed)
          continue;
      }
      kept_c.row(kept) = contacts.row(g);
      kept_n.row(kept) = normals.row(g);
      ++kept;
    }
  }
  if (kept < a.grasps) usage("could not draw enough grasps of that mix");
  GraspBatchView view;
  view.contacts = kept_c.data();
  view.normals = kept_n.data();
  view.count = a.grasps;
  view.contacts_per_grasp = a.contacts;

  // Facets per hull and the share of force-closed grasps, from the qhull reference; which
  // computation answered for the candidate (not timed).
  double facets = 0;
  Index closed = 0;
  std::map<Solver, Index> solvers;
  const Method candidate = method_of(a.method);
  const Want want = want_of(a.want);
  for (Index g = 0; g < a.grasps; ++g) {
    const Wrenches w = wrench_points(view, g, a.mu, wrench);
    const QualityResult r = quality_qhull(w);
    facets += r.facets;
    closed += r.force_closed;
    const ContactLayout layout{view.contacts + 3 * g * a.contacts, a.contacts, a.edges};
    ++solvers[evaluate(w, candidate, want, layout).solver];
  }
  std::printf(
      "grasps %lld  contacts %d  edges %d  mu %.3g  seed %llu  force-closed %.2f %%  "
      "facets/hull %.1f\n",
      static_cast<long long>(a.grasps), a.contacts, a.edges, a.mu,
      static_cast<unsigned long long>(a.seed), 100.0 * closed / a.grasps, facets / a.grasps);
  std::printf("answered by (%s):", a.method.c_str());
  for (const auto& [s, count] : solvers)
    std::printf(" %s %.2f %%", to_string(s), 100.0 * count / a.grasps);
  std::printf("\n");

  MatrixRM base, cand;
  const double t_base = time_batch(view, a, Method::Qhull, want, a.threads, base);
  const double t_cand = time_batch(view, a, candidate, want, a.threads, cand);
  std::printf("method qhull  mix %s  want %s  threads %d  %.2f us/grasp\n", a.mix.c_str(),
              a.want.c_str(), a.threads, 1e6 * t_base / a.grasps);
  std::printf(
      "method %s  mix %s  want %s  threads %d  %.2f us/grasp  speed-up %.1fx  "
      "max |diff| %.1e\n",
      a.method.c_str(), a.mix.c_str(), a.want.c_str(), a.threads, 1e6 * t_cand / a.grasps,
      t_base / t_cand, (base - cand).cwiseAbs().maxCoeff());
  return 0;
}
