// hinfcon-mpi: `hinfcon campaign` on MPI ranks (issue 19): `mpirun -n N hinfcon-mpi campaign FILE`.
// Rank 0 reads the options, runs the campaign as the master (campaign/mpi_executor.h) and writes
// every output; the other ranks only run what rank 0 hands them.
#include <mpi.h>

#include <cstdio>
#include <exception>

#include "campaign/evaluate_point.h"
#include "campaign/mpi_executor.h"
#include "commands.h"
#include "hinfcon/common/error.h"

namespace {

int run_rank0(int argc, char** argv) {
  CLI::App app{"hinfcon-mpi " HINFCON_VERSION
               " - hinfcon campaign on MPI ranks: mpirun -n N hinfcon-mpi campaign FILE [options]"};
  app.require_subcommand(1);
  hinfcon::cli::register_campaign(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const hinfcon::ConfigError& e) {
    std::fprintf(stderr, "hinfcon-mpi: error: %s\n", e.what());
    return 2;
  } catch (const hinfcon::NumericalError& e) {
    std::fprintf(stderr, "hinfcon-mpi: numerical failure: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hinfcon-mpi: error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rc = 0;
  if (hinfcon::cli::mpi_rank() == 0) {
    rc = run_rank0(argc, argv);
    hinfcon::cli::stop_campaign_workers();
  } else {
    rc = hinfcon::cli::serve_campaign_worker(hinfcon::cli::evaluate_point);
  }
  MPI_Finalize();
  return rc;
}
