#include "commands.h"
void hinfcon::cli::register_simulate(CLI::App& app) { (void)app; }
