#include "analysis/packing_stats.hpp"

#include <algorithm>
#include <cmath>

namespace packwave {

PackingStats packing_stats(const Simulation& sim, const PackingStatsOptions& options) {
  PackingStats s;
  const Grains& g = sim.grains();
  const Index n = g.size();
  s.grains = n;
  s.phi = sim.solid_fraction();
  s.stress = sim.stress();
  s.pressure = sim.pressure();

  const auto pairs = sim.neighbors().pairs();
  const auto& law = sim.law();
  std::vector<Index> touching;
  std::vector<int> count(static_cast<size_t>(n), 0);
  double fsum = 0.0;
  Index sliding = 0;
  std::vector<double> fne;
  for (size_t p = 0; p < pairs.size(); ++p) {
    const Vec3 r = sim.branch(pairs[p]);
    const double ri = g.radius[pairs[p].i];
    const double rj = g.radius[pairs[p].j];
    const double h = ri + rj - r.norm();
    if (h <= 0.0) continue;
    const double f = law.normal_force(ri * rj / (ri + rj), h);
    touching.push_back(static_cast<Index>(p));
    fne.push_back(f);
    fsum += f;
    ++count[pairs[p].i];
    ++count[pairs[p].j];
    const Vec3 nrm = r.normalized();
    s.fabric += nrm * nrm.transpose();
    const double ft = sim.history()[p].tangential_force.norm();
    if (law.friction > 0.0 && ft >= law.friction * f * (1.0 - 1e-9)) ++sliding;
  }
  s.contacts = static_cast<Index>(touching.size());
  if (s.contacts > 0) {
    s.fabric /= double(s.contacts);
    s.mean_normal_force = fsum / double(s.contacts);
    s.sliding_fraction = double(sliding) / double(s.contacts);
  }
  const int maxc = n > 0 ? *std::max_element(count.begin(), count.end()) : 0;
  s.contact_numbers.assign(static_cast<size_t>(maxc) + 1, 0);
  for (int c : count) ++s.contact_numbers[c];

  s.normal_force_histogram.assign(static_cast<size_t>(options.force_bins), 0);
  if (s.mean_normal_force > 0.0)
    for (double f : fne) {
      const int b = std::min(options.force_bins - 1,
                             static_cast<int>(f / s.mean_normal_force / options.force_bin_width));
      ++s.normal_force_histogram[b];
    }

  // Rattlers: recursive removal of grains with fewer than min_contacts contacts,
  // with a work list over a per-grain adjacency (linear in the contact count).
  std::vector<Index> adj_begin(static_cast<size_t>(n) + 1, 0);
  for (Index p : touching) {
    ++adj_begin[pairs[p].i + 1];
    ++adj_begin[pairs[p].j + 1];
  }
  for (Index k = 0; k < n; ++k) adj_begin[k + 1] += adj_begin[k];
  std::vector<Index> adj(static_cast<size_t>(adj_begin[n]));
  {
    std::vector<Index> fill(adj_begin.begin(), adj_begin.end() - 1);
    for (Index p : touching) {
      adj[fill[pairs[p].i]++] = pairs[p].j;
      adj[fill[pairs[p].j]++] = pairs[p].i;
    }
  }
  s.rattler.assign(static_cast<size_t>(n), 0);
  std::vector<int> live = count;
  std::vector<Index> work;
  for (Index k = 0; k < n; ++k)
    if (live[k] < options.min_contacts) {
      s.rattler[k] = 1;
      work.push_back(k);
    }
  while (!work.empty()) {
    const Index k = work.back();
    work.pop_back();
    for (Index q = adj_begin[k]; q < adj_begin[k + 1]; ++q) {
      const Index m = adj[q];
      if (s.rattler[m]) continue;
      if (--live[m] < options.min_contacts) {
        s.rattler[m] = 1;
        work.push_back(m);
      }
    }
  }
  Index rattlers = 0;
  for (char r : s.rattler) rattlers += r;
  for (Index p : touching)
    if (!s.rattler[pairs[p].i] && !s.rattler[pairs[p].j]) ++s.backbone_contacts;
  if (n > 0) {
    s.x0 = double(rattlers) / double(n);
    s.z = 2.0 * double(s.backbone_contacts) / double(n);
    s.z_star = rattlers < n ? s.z / (1.0 - s.x0) : 0.0;
  }
  return s;
}

}  // namespace packwave
