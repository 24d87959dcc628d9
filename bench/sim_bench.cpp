// bench/sim_bench.cpp — a whole simulated control tick, models included.
//
// The closed loop of deckland-sim / deckland-campaign in geometric-camera
// mode: sim::World with the deckland LandingController (default Params, as
// deckland-campaign's `deckland`), sea state 3, 0.35 m/s drift, no wind. One
// iteration is one 50 Hz control period: World::step() until the controller
// has stepped (two 10 ms physics ticks: vessel motion, wind, quadrotor,
// contact, the host's navigation error, the ultrasonic, the geometric camera
// with its latency, the controller's inputs and step, the PX4-like position
// controller, the flight record). When a landing ends a new one starts (new
// seed) outside the timed region, so the mean covers every phase of a
// landing in the proportion a campaign meets them. Counter: physics_ticks per
// iteration; landings, the flights started.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>

#include "deckland/landing_controller.hpp"
#include "deckland/sim/scenario.hpp"
#include "deckland/sim/world.hpp"
#include "deckland/vision/pad_layout.hpp"

namespace {

using Controller = deckland::LandingController<double>;
using World = deckland::sim::World<Controller>;

struct Flight {
  explicit Flight(std::uint64_t seed) {
    sc.seed = seed;
    sc.hs_m = deckland::sim::significant_wave_height_m(3);
    sc.drift_mps = 0.35;
    controller = std::make_unique<Controller>(deckland::reference_pad<double>(),
                                              deckland::sim::host_params(sc, deckland::LandingParams<double>{}));
    world = std::make_unique<World>(sc, *controller);
  }
  deckland::sim::Scenario sc;
  std::unique_ptr<Controller> controller;
  std::unique_ptr<World> world;
};

void BM_Sim_ControlTick(benchmark::State& state) {
  std::uint64_t seed = 1;
  auto flight = std::make_unique<Flight>(seed);
  double physics = 0.0, ticks = 0.0, landings = 1.0;
  for (auto _ : state) {
    bool alive = true;
    do {
      alive = flight->world->step();
      physics += 1.0;
    } while (alive && !flight->world->control_tick());
    ticks += 1.0;
    if (!alive) {
      state.PauseTiming();
      flight = std::make_unique<Flight>(++seed);
      landings += 1.0;
      state.ResumeTiming();
    }
  }
  state.counters["physics_ticks"] = physics / ticks;
  state.counters["landings"] = landings;
}
BENCHMARK(BM_Sim_ControlTick);

}  // namespace
