// deckland-fsm-diagram: prints the landing state machine from its table.
//   deckland-fsm-diagram            Mermaid stateDiagram-v2 (as in the README)
//   deckland-fsm-diagram --dot      Graphviz DOT
#include <cstdio>
#include <cstring>

#include "deckland/fsm/landing_fsm.hpp"

int main(int argc, char** argv) {
  using namespace deckland;
  bool dot = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--dot") == 0) {
      dot = true;
    } else if (std::strcmp(argv[i], "--mermaid") == 0) {
      dot = false;
    } else if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf("usage: deckland-fsm-diagram [--mermaid | --dot]\n"
                  "  prints the landing state machine from its transition table: Mermaid stateDiagram-v2\n"
                  "  (the default, as in the README) or Graphviz DOT\n");
      return 0;
    } else {
      std::fprintf(stderr, "deckland-fsm-diagram: unknown flag '%s' (use --mermaid or --dot)\n", argv[i]);
      return 2;
    }
  }
  const auto state_name = [](LandingState s) { return to_string(s); };
  const auto guard_name = [](LandingGuard g) { return to_string(g); };
  const auto out = [](const char* text) { std::fputs(text, stdout); };
  if (dot) {
    fsm::write_dot(kLandingTable, LandingState::Rendezvous, state_name, guard_name, out);
  } else {
    fsm::write_mermaid(kLandingTable, LandingState::Rendezvous, state_name, guard_name, out);
  }
  return 0;
}
