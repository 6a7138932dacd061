#include <string>

#include "safety/filter.hpp"

namespace fg {

Table filter_table(const FilterResult& r) {
  Table t;
  t.columns = {"t", "x", "y", "z", "vx", "vy", "vz", "xr", "yr", "zr", "h_min"};
  const std::size_t nj = r.samples.empty() ? 0 : static_cast<std::size_t>(r.samples.front().q.size());
  for (const char* pre : {"q", "dq", "tau"})
    for (std::size_t j = 0; j < nj; ++j) t.columns.push_back(pre + std::to_string(j + 1));
  const bool body = !r.body_names.empty();
  if (body) {
    t.columns.push_back("h_body_min");
    t.columns.push_back("body");
  }
  t.rows.reserve(r.samples.size());
  for (const auto& s : r.samples) {
    std::vector<double> row = {s.t,     s.p.x(),     s.p.y(),     s.p.z(),     s.v.x(), s.v.y(),
                               s.v.z(), s.p_ref.x(), s.p_ref.y(), s.p_ref.z(), s.h_min};
    for (const JointVector* v : {&s.q, &s.dq, &s.tau})
      for (std::size_t j = 0; j < nj; ++j)
        row.push_back(j < static_cast<std::size_t>(v->size()) ? (*v)[j] : 0.0);
    if (body) {
      row.push_back(s.h_body_min);
      row.push_back(static_cast<double>(s.body_argmin));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace fg
