// The `lincov` program: see lincov/cli.h for the commands and exit statuses.
#include "lincov/cli/cli.h"

int main(int argc, char** argv) {
  lincov::InstallInterruptHandler();  // first, so an early Ctrl-C also ends with 130
  return lincov::RunCli(argc, argv);
}
