// ns per evaluation of M, C, C b, G, the regressor Ω1 of (8) and τ = M a + C b + G for serial
// chains of 2, 3 and 6 joints, with the analytic planar2 arm for reference. Run:
//   build/tests/bench_robot [--benchmark_filter=puma560]
#include <benchmark/benchmark.h>

#include <functional>
#include <memory>
#include <string>

#include "hinfcon/robot/builtin_robots.h"
#include "hinfcon/robot/planar2.h"
#include "hinfcon/robot/serial_chain.h"

namespace hinfcon {
namespace {

struct State {
  Vec q, qd, a, b;
  explicit State(int n) : q(n), qd(n), a(n), b(n) {
    for (int i = 0; i < n; ++i) {
      q[i] = 0.3 + 0.4 * i;
      qd[i] = 0.5 - 0.2 * i;
      a[i] = -0.7 + 0.3 * i;
      b[i] = 0.2 + 0.1 * i;
    }
  }
};

// The planar2 reference arm as a two-joint chain (standard DH, frames at the link ends).
std::shared_ptr<SerialChain> planar2_chain(const Planar2Params& p) {
  DhTable t;
  t.name = "planar2-chain";
  const double l[2] = {p.l1, p.l2}, lc[2] = {p.lc1, p.lc2}, m[2] = {p.m1, p.m2},
               I[2] = {p.I1, p.I2};
  for (int i = 0; i < 2; ++i) {
    DhRow r;
    r.a = l[i];
    r.link.mass = m[i];
    r.link.com = Vec3(lc[i] - l[i], 0.0, 0.0);
    r.link.inertia = Vec3(1e-3, I[i], I[i]).asDiagonal();
    t.rows.push_back(r);
  }
  t.gravity = Vec3(p.gx, p.gy, 0.0);
  return make_serial_chain(t);
}

void add(const std::string& name, std::function<void(benchmark::State&)> f) {
  benchmark::RegisterBenchmark(name.c_str(), std::move(f));
}

void register_model(const std::string& label, std::shared_ptr<const RobotModel> robot) {
  const auto s = std::make_shared<State>(robot->dof());
  add(label + "/M", [robot, s](benchmark::State& st) {
    Mat M;
    for (auto _ : st) {
      robot->mass_matrix(s->q, M);
      benchmark::DoNotOptimize(M.data());
    }
  });
  add(label + "/C", [robot, s](benchmark::State& st) {
    Mat C;
    for (auto _ : st) {
      robot->coriolis(s->q, s->qd, C);
      benchmark::DoNotOptimize(C.data());
    }
  });
  add(label + "/G", [robot, s](benchmark::State& st) {
    Vec G;
    for (auto _ : st) {
      robot->gravity(s->q, G);
      benchmark::DoNotOptimize(G.data());
    }
  });
  add(label + "/Omega1", [robot, s](benchmark::State& st) {
    Regressor W;
    for (auto _ : st) {
      robot->regressor(s->q, s->qd, s->a, s->b, W);
      benchmark::DoNotOptimize(W.data());
    }
  });
  const auto chain = std::dynamic_pointer_cast<const SerialChain>(robot);
  if (!chain) {
    add(label + "/Cb", [robot, s](benchmark::State& st) {
      Mat C;
      Vec Cb;
      for (auto _ : st) {
        robot->coriolis(s->q, s->qd, C);
        Cb.noalias() = C * s->b;
        benchmark::DoNotOptimize(Cb.data());
      }
    });
    return;
  }
  add(label + "/Cb", [chain, s](benchmark::State& st) {
    Vec Cb;
    for (auto _ : st) {
      chain->coriolis_product(s->q, s->qd, s->b, Cb);
      benchmark::DoNotOptimize(Cb.data());
    }
  });
  add(label + "/Ma+Cb+G", [chain, s](benchmark::State& st) {
    Vec tau;
    for (auto _ : st) {
      chain->slotine_li_torque(s->q, s->qd, s->a, s->b, tau);
      benchmark::DoNotOptimize(tau.data());
    }
  });
}

}  // namespace
}  // namespace hinfcon

int main(int argc, char** argv) {
  using namespace hinfcon;
  Planar2Params p;
  p.gy = -9.81;
  register_model("planar2-analytic", std::make_shared<Planar2Arm>(p));
  register_model("planar2-chain", planar2_chain(p));
  register_model("planar3", make_builtin_robot("planar3"));
  register_model("puma560", make_builtin_robot("puma560"));
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
