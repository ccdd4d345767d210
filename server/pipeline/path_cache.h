// Measured path choices kept on disk per machine class and build, so a process measures only
// when nothing on this machine has measured that build before.
#pragma once

#include <optional>
#include <string>

#include "base/kernel_isa.h"
#include "pipeline/path_choice.h"

namespace hdrcast {

// The cache's folder: HDRCAST_CACHE_DIR when set (set and empty: no cache), else
// $XDG_CACHE_HOME/hdrcast, else $HOME/.cache/hdrcast; nullopt when there is none.
std::optional<std::string> path_cache_dir();

// What a cached choice is valid for: the CPU (model name, family, model), the instruction set,
// the hardware threads and the executable's GNU build ID (a rebuilt binary measures afresh).
std::string machine_class_key(KernelIsa isa);

// The choice stored under `key` in `dir`/paths.json; nullopt when the file is missing, does not
// parse, or has no valid entry for the key (a broken cache is measured over, never an error).
std::optional<PathChoice> load_cached_paths(const std::string& dir, const std::string& key);
// Adds or replaces the entry (at most kMaxCachedMachines, the oldest dropped), writing a
// temporary and renaming it so a reader never sees half a file. False when it cannot write.
constexpr int kMaxCachedMachines = 32;
bool store_cached_paths(const std::string& dir, const std::string& key, const PathChoice& c);

}  // namespace hdrcast
