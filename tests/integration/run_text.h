#pragma once
// Runs a problem given as YAML text through problem::run into a scratch directory and reads its
// summary.json and globals.csv back (integration tests of whole runs).
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "mortise/input/input_reader.h"
#include "mortise/problem/run.h"

namespace mortise::run_text {

struct Outcome {
  problem::RunResult result;
  nlohmann::json summary;
  /// globals.csv: its header's columns and a row of numbers per line.
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// The value of `column` in row `row` (NaN if there is no such column).
  double global(std::size_t row, const std::string& column) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == column && row < rows.size()) return rows[row][c];
    return std::nan("");
  }
};

inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("mortise_run_text_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

/// Runs `yaml` (parsed as `<name>.yaml`); exceptions of the run propagate.
inline Outcome run(const std::string& name, const std::string& yaml) {
  const input::ProblemConfig config = input::parse_problem(yaml, name + ".yaml");
  problem::RunOptions options;
  options.output_directory = scratch(name);
  Outcome o;
  o.result = problem::run(config, options);
  if (std::ifstream in(*options.output_directory / "summary.json"); in)
    o.summary = nlohmann::json::parse(in);
  if (std::ifstream in(*options.output_directory / "globals.csv"); in) {
    std::string line, cell;
    if (std::getline(in, line)) {
      std::stringstream header(line);
      while (std::getline(header, cell, ',')) o.columns.push_back(cell);
    }
    while (std::getline(in, line)) {
      std::stringstream row(line);
      std::vector<double>& values = o.rows.emplace_back();
      while (std::getline(row, cell, ',')) values.push_back(std::stod(cell));
    }
  }
  return o;
}

}  // namespace mortise::run_text
