// Every conformal method of the family on a hemisphere refined three times: a discrete map cannot be exactly
// conformal on a curved surface, but its mean angle distortion (the pipeline's own qc mean) must fall toward 1
// at first order, as the edges halve.
#include <gtest/gtest.h>

#include <cstdio>

#include "metrics/metrics.h"
#include "param/param.h"
#include "support/fixtures.h"
#include "unfold_test_meshes.h"

namespace unfold {
namespace {

TEST(ConformalFamily, QcMeanFallsTowardOneAsAHemisphereIsRefined) {
  for (const char* name : {"lscm", "abf", "bff", "cetm", "circle_patterns"}) {
    SCOPED_TRACE(name);
    auto method = method_from_name(name);
    ASSERT_TRUE(method);
    double previous = 1e9;
    for (int k : {1, 2, 4, 8}) {
      const Chart chart = test_meshes::to_chart(fixtures::hemisphere(4 * k, 12 * k));
      RunContext run;
      auto uv = parameterize(chart, *method, run);
      ASSERT_TRUE(uv) << uv.error().message;
      const ChartGate gate = check_chart(chart.positions, chart.triangles, uv->uv);
      std::printf("%-16s hemisphere(%d, %d): qc mean %.6f\n", name, 4 * k, 12 * k, gate.qc_mean);
      EXPECT_EQ(gate.flipped, 0u);
      EXPECT_GT(gate.qc_mean, 1.0);
      EXPECT_LT(gate.qc_mean - 1.0, 0.6 * (previous - 1.0)) << k;
      previous = gate.qc_mean;
    }
    EXPECT_LT(previous, 1.025);
  }
}

}  // namespace
}  // namespace unfold
