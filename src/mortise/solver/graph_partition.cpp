#include "mortise/solver/graph_partition.h"

#include <cstdint>
#include <cstdio>  // scotch.h uses FILE and the fixed-width types without including them

#include "mortise/base/error.h"

#if MORTISE_HAVE_PETSC
#include <scotch.h>
#endif

namespace mortise::solver {

bool graph_partitioner_available() {
  return MORTISE_HAVE_PETSC != 0;
}

#if MORTISE_HAVE_PETSC
namespace {

void check_scotch(int code, const char* what) {
  if (code != 0) throw Error(fmt::format("Scotch failed in {} (error {})", what, code));
}

/// Scotch's objects, released in reverse order however the partition ends.
struct ScotchPartition {
  SCOTCH_Context context;
  SCOTCH_Graph graph, bound;
  SCOTCH_Strat strategy;
  bool context_ok = false, graph_ok = false, bound_ok = false, strategy_ok = false;
  ~ScotchPartition() {
    if (strategy_ok) SCOTCH_stratExit(&strategy);
    if (bound_ok) SCOTCH_graphExit(&bound);
    if (graph_ok) SCOTCH_graphExit(&graph);
    if (context_ok) SCOTCH_contextExit(&context);
  }
};

}  // namespace
#endif

std::vector<int> partition_graph(const Graph& graph, int n_parts) {
  MORTISE_CHECK(n_parts >= 1, "partition_graph: {} parts requested", n_parts);
  const Index n = graph.n_vertices();
  MORTISE_CHECK(n >= 0 && graph.offsets.front() == 0 &&
                    static_cast<std::size_t>(graph.offsets.back()) == graph.adjacency.size(),
                "partition_graph: inconsistent compressed rows ({} offsets, {} neighbours)",
                graph.offsets.size(), graph.adjacency.size());
  std::vector<int> part(static_cast<std::size_t>(n), 0);
  if (n_parts == 1 || n == 0) return part;
#if MORTISE_HAVE_PETSC
  static_assert(sizeof(SCOTCH_Num) == sizeof(Index), "Scotch's integers are Mortise's Index");
  // Scotch in deterministic mode with a fixed seed: the same graph gives the same parts in every
  // run and on every process (PETSc's MatPartitioning does not expose this, and its PT-Scotch
  // partitions of one graph differ from call to call).
  ScotchPartition s;
  check_scotch(SCOTCH_contextInit(&s.context), "SCOTCH_contextInit");
  s.context_ok = true;
  check_scotch(SCOTCH_contextOptionSetNum(&s.context, SCOTCH_OPTIONNUMDETERMINISTIC, 1),
               "SCOTCH_contextOptionSetNum (deterministic)");
  check_scotch(SCOTCH_contextOptionSetNum(&s.context, SCOTCH_OPTIONNUMRANDOMFIXEDSEED, 1),
               "SCOTCH_contextOptionSetNum (fixed seed)");
  check_scotch(SCOTCH_contextRandomClone(&s.context), "SCOTCH_contextRandomClone");
  SCOTCH_contextRandomReset(&s.context);
  check_scotch(SCOTCH_graphInit(&s.graph), "SCOTCH_graphInit");
  s.graph_ok = true;
  check_scotch(SCOTCH_graphBuild(&s.graph, 0, n, graph.offsets.data(), nullptr, nullptr, nullptr,
                                 static_cast<SCOTCH_Num>(graph.adjacency.size()),
                                 graph.adjacency.data(), nullptr),
               "SCOTCH_graphBuild");
  check_scotch(SCOTCH_graphCheck(&s.graph), "SCOTCH_graphCheck (the graph is malformed)");
  check_scotch(SCOTCH_graphInit(&s.bound), "SCOTCH_graphInit");
  s.bound_ok = true;
  check_scotch(SCOTCH_contextBindGraph(&s.context, &s.graph, &s.bound), "SCOTCH_contextBindGraph");
  check_scotch(SCOTCH_stratInit(&s.strategy), "SCOTCH_stratInit");
  s.strategy_ok = true;
  // Quality over speed (the partition is computed once), at most 3 % imbalance.
  check_scotch(SCOTCH_stratGraphMapBuild(&s.strategy, SCOTCH_STRATQUALITY, n_parts, 0.03),
               "SCOTCH_stratGraphMapBuild");
  check_scotch(SCOTCH_graphPart(&s.bound, n_parts, &s.strategy, part.data()), "SCOTCH_graphPart");
  return part;
#else
  throw Error(fmt::format(
      "partitioning a graph into {} parts needs Scotch (built with PETSc), which this build has "
      "not",
      n_parts));
#endif
}

}  // namespace mortise::solver
