// ite: Intelligent Trial and Error (Cully, Clune, Tarapore & Mouret, Nature 2015).
#include <CLI/CLI.hpp>
#include <exception>
#include <fmt/core.h>
#include <string>

#include "apps/ite/arm_commands.hpp"
#include "apps/ite/commands.hpp"
#include "apps/ite/distributed.hpp"
#include "apps/ite/hexapod_experiments.hpp"
#include "apps/ite/physics_option.hpp"
#include "ite/core/error.hpp"
#include "ite/core/number.hpp"
#include "ite/core/version.hpp"

// an error line is cut here: a value of a megabyte is not echoed whole
constexpr std::size_t kMaxMessage = 2000;

int main(int argc, char** argv) {
  ite::app::Distributed dist(&argc, &argv);
  CLI::App app{"ite: Intelligent Trial and Error (Cully et al., Nature 2015) -- robots that adapt "
               "to damage in a few trials"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(ite::version()) + " (" +
                                        std::string(ite::git_revision()) + ")");
  ite::app::add_eval_command(app);
  ite::app::add_map_command(app, dist);
  ite::app::add_adapt_command(app);
  ite::app::add_plot_command(app);
  CLI::App* experiment = app.add_subcommand(
      "experiment", "The paper's experiments: raw CSV, summary.json, figures and a report");
  experiment->require_subcommand(1);
  ite::app::add_hexapod_experiments(*experiment, dist);
  ite::app::add_arm_experiment(*experiment);
#ifdef ITE_WITH_RENDER
  ite::app::add_render_command(app);
#endif
  ite::app::add_model_command(app);
  const std::string rank =
      dist.size() > 1 ? fmt::format(" (rank {} of {})", dist.rank(), dist.size()) : "";
  int code = 0;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      return app.exit(e);
    }
    fmt::print(stderr, "error: {} (see 'ite --help')\n",
               ite::quote_for_message(e.what(), kMaxMessage));
    code = 2;
  } catch (const ite::app::Interrupted&) {
    code = 130;
  } catch (const ite::ConfigError& e) {
    fmt::print(stderr, "error{}: {}\n", rank, ite::quote_for_message(e.what(), kMaxMessage));
    code = 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "error{}: {}\n", rank, ite::quote_for_message(e.what(), kMaxMessage));
    code = 1;
  }
  if (code != 0 && code != 130) {
    dist.abort(code);
  }
  if (code == 0 || code == 130) {
    dist.stop();
  }
  return code;
}
