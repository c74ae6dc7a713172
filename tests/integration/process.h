// Child processes for multi-process tests: the programs' own (tools/process), under the names
// the tests use.
#pragma once

#include "tools/process/child_process.h"

namespace maglev::testing {

using Process = process::ChildProcess;
using CommandResult = process::CommandResult;
using process::run_command;

}  // namespace maglev::testing
