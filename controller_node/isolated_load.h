#pragma once

#include <functional>
#include <optional>
#include <string>

namespace maglev::controller_node {

/// Runs `load` in a forked child and reports what only a separate process can survive: a crash
/// (a signal) or a hang longer than `timeout_s`. A plugin library's factory, parser and builder
/// are code this process did not write, and they run before the node has announced itself; if
/// one of them dies, the operator must get one clear line naming the controller file and the
/// signal, and the rig must never see the node. Errors that `load` throws are not reported here:
/// the child exits quietly and the caller repeats the load, which throws the same error in its
/// own process. Call it before any thread exists (fork copies only the calling thread).
std::optional<std::string> crash_of_isolated_load(const std::function<void()>& load,
                                                  double timeout_s = 60.0);

}  // namespace maglev::controller_node
