#include "mortise/problem/output_directory.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "mortise/output/pvd_writer.h"
#include "mortise/problem/global_values.h"
#include "mortise/problem/restart.h"
#include "mortise/problem/result_writer.h"
#include "mortise/problem/run_summary.h"

namespace mortise::problem {

void prepare_output_directory(const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec)
    throw OutputError(fmt::format("cannot create the output directory '{}': {}", directory.string(),
                                  ec.message()));
  if (!fs::is_directory(directory, ec))
    throw OutputError(
        fmt::format("the output directory '{}' is not a directory", directory.string()));
  const fs::path probe = directory / ".mortise_write_test";
  {
    std::ofstream out(probe, std::ios::trunc);
    out << "mortise\n";
    out.flush();
    if (!out) {
      out.close();
      fs::remove(probe, ec);
      throw OutputError(fmt::format("the output directory '{}' is not writable: {}",
                                    directory.string(), std::strerror(errno)));
    }
  }
  fs::remove(probe, ec);
}

std::size_t remove_previous_results(const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(directory, ec)) return 0;
  const std::string own[] = {exodus_file_name,
                             summary_file_name,
                             std::string(summary_file_name) + ".tmp",
                             log_file_name,
                             globals_file_name,
                             std::string(globals_file_name) + ".tmp",
                             restart_file_name,
                             std::string(restart_file_name) + ".tmp"};
  std::vector<fs::path> stale;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory)) {
    if (!entry.is_regular_file(ec)) continue;
    const std::string name = entry.path().filename().string();
    // Interface series: interface_<name>.pvd and interface_<name>_<step>.vtu (interface_output.h).
    const auto ends_with = [&](std::string_view suffix) {
      return name.size() >= suffix.size() &&
             name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    const bool interface_series =
        name.rfind("interface_", 0) == 0 &&
        (ends_with(".pvd") || ends_with(".vtu") || ends_with(".pvd.tmp") || ends_with(".vtu.tmp"));
    if (output::is_series_file(name, results_base) || interface_series ||
        std::find(std::begin(own), std::end(own), name) != std::end(own))
      stale.push_back(entry.path());
  }
  for (const fs::path& p : stale) {
    fs::remove(p, ec);
    MORTISE_CHECK(!ec, "cannot remove '{}' of an earlier run: {}", p.string(), ec.message());
  }
  return stale.size();
}

}  // namespace mortise::problem
