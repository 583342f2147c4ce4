#include "trpo_ros/core/progress_csv.h"

#include <charconv>
#include <sstream>

namespace trpo_ros {

const std::string& progressHeader() {
  static const std::string header =
      "iteration,policy_version,env_steps,episodes,wall_seconds,mean_return,kl,max_kl,entropy,"
      "surrogate_before,surrogate_after,surrogate_improvement,expected_improvement,"
      "cg_iterations,cg_residual,line_search_steps,step_accepted,value_loss,sampling_seconds,"
      "update_seconds";
  return header;
}

std::string exactNumber(double value) {
  char buffer[32];  // the longest shortest form of a double is 24 characters
  const std::to_chars_result end = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, end.ptr);
}

std::string progressRow(const IterationResult& r, double wall_seconds, double sampling_seconds) {
  const TrpoStats& p = r.trpo;
  std::ostringstream row;
  row << r.iteration << ',' << r.policy_version << ',' << r.env_steps << ',' << r.episodes << ','
      << exactNumber(wall_seconds) << ',' << exactNumber(r.mean_return) << ','
      << exactNumber(p.mean_kl) << ',' << exactNumber(p.max_kl) << ',' << exactNumber(p.entropy)
      << ',' << exactNumber(p.surrogate_before) << ',' << exactNumber(p.surrogate_after) << ','
      << exactNumber(p.actual_improvement) << ',' << exactNumber(p.expected_improvement) << ','
      << p.cg_iterations << ',' << exactNumber(p.cg_residual) << ',' << p.line_search_steps
      << ',' << (p.accepted ? 1 : 0) << ',' << exactNumber(r.value_loss) << ','
      << exactNumber(sampling_seconds) << ',' << exactNumber(r.update_seconds);
  return row.str();
}

}  // namespace trpo_ros
