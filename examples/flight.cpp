// examples/flight.cpp — one simulated flight (see flight.hpp), compiled once
// and linked into deckland-sim and deckland-campaign: the whole closed loop
// (World, LandingController, the baseline) is the heaviest code to compile.
#include "flight.hpp"

#include <chrono>
#include <type_traits>

#include "deckland/landing_controller.hpp"
#include "deckland/sim/baseline_controller.hpp"
#include "deckland/sim/world.hpp"
#if defined(DECKLAND_EXAMPLES_HAVE_APRILTAG)
#include "deckland/sim/rendered_camera.hpp"
#endif

namespace deckland::examples {

/// The LandingParams each controller flies with in this simulator.
LandingParams<double> params_for(const FlightOptions& o) {
  LandingParams<double> base =
      o.controller == ControllerKind::Paper ? LandingParams<double>::paper() : LandingParams<double>{};
  if (o.controller == ControllerKind::Deckland && o.deck_accel_prediction) base.deck_accel_prediction = true;
  if (o.controller == ControllerKind::Deckland && o.heave_second_order)
    base.heave.deck_accel_model = DeckAccelModel::SecondOrder;
  return sim::host_params(o.scenario, base);
}

FlightOutput fly(const FlightOptions& o, const std::function<void(const sim::TickRecord&)>& on_tick,
                 const std::function<void(const LandingEvent&)>& on_event) {
  FlightOutput out;
  const auto t0 = std::chrono::steady_clock::now();
  const LandingParams<double> lp = params_for(o);
  const auto run = [&](auto& controller, auto& world) {
    std::size_t seen = 0;
    while (world.step()) {
      const auto& ev = controller.events();
      const std::size_t total = ev.size() + ev.dropped();
      for (; seen < total; ++seen) {
        if (seen < ev.dropped()) continue;
        const LandingEvent& e = ev[seen - ev.dropped()];
        out.events.push_back(e);
        on_event(e);
      }
      if (world.control_tick()) on_tick(world.last_record());
    }
    out.result = world.result();
  };
  const auto with_camera = [&](auto& controller) {
#if defined(DECKLAND_EXAMPLES_HAVE_APRILTAG)
    if (o.rendered_camera) {
      sim::World<std::remove_reference_t<decltype(controller)>, sim::RenderedCameraSource> world(
          o.scenario, controller, sim::WorldParams{}, reference_pad<double>(), sim::RenderedCameraSource());
      run(controller, world);
      out.rendered_frame_ms = world.camera_source().mean_frame_ms();
      return;
    }
#endif
    sim::World<std::remove_reference_t<decltype(controller)>> world(o.scenario, controller);
    run(controller, world);
  };
  if (o.controller == ControllerKind::Baseline) {
    sim::BaselineController controller(reference_pad<double>(), lp);
    with_camera(controller);
  } else {
    LandingController<double> controller(reference_pad<double>(), lp);
    with_camera(controller);
    out.pad_retractions = controller.pad_tracker().retractions();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace deckland::examples
