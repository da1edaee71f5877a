// hinfcon: verification and analysis suite for nonlinear adaptive H∞ control of constrained
// manipulators with input nonlinearity.
//
// Exit status: 0 done, 2 bad input (including command-line parse errors), 3 numerical failure
// (or a check whose evidence is not finite: verdict invalid), 1 an unexpected error, 128 + the
// signal (130 SIGINT, 143 SIGTERM) when interrupted. Every error is one line on stderr.
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "commands.h"
#include "hinfcon/common/error.h"
#include "hinfcon/common/interrupt.h"

namespace {

// CLI11's message on one line.
std::string one_line(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// The one line of an interrupted command; the temporaries go first.
int interrupted(int signal) {
  hinfcon::remove_registered_temporaries();
  std::fprintf(stderr, "hinfcon: %s: stopped, temporaries removed, earlier results kept\n",
               hinfcon::Interrupted(signal).what());
  return 128 + signal;
}

int run(CLI::App& app, int argc, char** argv) {
  // A failure while a signal is pending (gnuplot killed by the same Ctrl-C, say) is the signal's.
  const auto failed = [](const char* kind, const std::string& what, int status) {
    if (const int s = hinfcon::interrupt_signal()) return interrupted(s);
    std::fprintf(stderr, "hinfcon: %s: %s\n", kind, what.c_str());
    return status;
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = one_line(e.what());
    const CLI::App& root = app;
    const auto commands = root.get_subcommands([](const CLI::App*) { return true; });
    if (argc > 1 && argv[1][0] != '-') {
      bool known = false;
      std::string names;
      for (const CLI::App* c : commands) {
        known |= c->get_name() == argv[1];
        names += (names.empty() ? "" : ", ") + c->get_name();
      }
      if (!known) what = "unknown command '" + std::string(argv[1]) + "' (known: " + names + ")";
    }
    std::fprintf(stderr, "hinfcon: error: %s (see --help)\n", what.c_str());
    return 2;
  } catch (const hinfcon::ConfigError& e) {
    return failed("error", one_line(e.what()), 2);
  } catch (const hinfcon::NumericalError& e) {
    const std::string what = e.what(), prefix = "numerical failure: ";  // said once
    return failed("numerical failure",
                  one_line(what.compare(0, prefix.size(), prefix) == 0 ? what.substr(prefix.size())
                                                                       : what),
                  3);
  } catch (const hinfcon::cli::InvalidVerdict& e) {
    return failed("invalid", one_line(e.what()), 3);
  } catch (const hinfcon::Interrupted& e) {
    return interrupted(e.signal());
  } catch (const std::bad_alloc&) {
    return failed("error", "out of memory", 1);
  } catch (const std::exception& e) {
    return failed("error", one_line(e.what()), 1);
  }
  if (const int s = hinfcon::interrupt_signal()) {  // arrived after the last check
    std::fprintf(stderr, "hinfcon: %s after the results were complete; they were kept\n",
                 hinfcon::Interrupted(s).what());
    return 128 + s;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  hinfcon::install_interrupt_handlers();
  CLI::App app{
      "hinfcon " HINFCON_VERSION
      " - verify the adaptive H-infinity force/position controllers of \"Nonlinear Adaptive "
      "H-infinity Control of Constrained Robotic Manipulators with Input Nonlinearity\"."};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Print help for every subcommand");
  hinfcon::cli::register_simulate(app);
  hinfcon::cli::register_worstcase(app);
  hinfcon::cli::register_hinf_norm(app);
  hinfcon::cli::register_bench(app);
  hinfcon::cli::register_fit(app);
  hinfcon::cli::register_check(app);
  hinfcon::cli::register_reproduce(app);
  hinfcon::cli::register_check_hji(app);
  hinfcon::cli::register_gain(app);
  hinfcon::cli::register_inspect(app);
  hinfcon::cli::register_campaign(app);
  const int status = run(app, argc, argv);
  hinfcon::remove_registered_temporaries();
  return status;
}
