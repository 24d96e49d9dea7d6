// The quality of one three-contact grasp through the installed public API: the fast path
// (evaluate through quality()), qhull (libqhull_r) and the batch (OpenMP) must all link and agree.
#include <fgrasp/batch.hpp>
#include <fgrasp/quality.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace fgrasp;
  Grasp g;
  g.contacts.resize(3, 3);
  g.contacts << 1.0, 0.0, 0.0, -0.5, 0.87, 0.0, -0.5, -0.87, 0.0;
  g.normals = -g.contacts;
  const double mu = 0.6;
  const double expected = 0.326993890777253;  // Q_0.6 of this grasp

  const QualityResult fast = quality(g, mu);
  const QualityResult ref = evaluate(wrench_points(g, mu), Method::Qhull, Want::Signed);
  GraspBatchView batch;
  batch.contacts = g.contacts.data();
  batch.normals = g.normals.data();
  batch.count = 1;
  batch.contacts_per_grasp = 3;
  BatchOptions options;
  options.threads = 2;
  MatrixRM out;
  quality_batch(batch, {mu}, options, Want::Quality, out);

  std::printf("Q_0.6: %.17g (%s), qhull %.17g, batch %.17g\n", fast.quality, to_string(fast.solver),
              ref.quality, out(0, 0));
  const bool ok = fast.force_closed && std::abs(fast.quality - expected) <= 1e-12 &&
                  std::abs(ref.quality - expected) <= 1e-9 && out(0, 0) == fast.quality;
  if (!ok) std::printf("expected %.17g from every path\n", expected);
  return ok ? 0 : 1;
}
