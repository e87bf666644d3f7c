// SPDX-License-Identifier: BSD-3-Clause
#include "app/cli.h"

int main(int argc, char** argv) { return phd::app::run_cli(argc, argv); }
