#pragma once
// Contacts from pair dumps (`dump local`, e.g. LIGGGHTS's compute pair/gran/local pos id force),
// matched to the atom frames by timestep: each entry gives the two grains' positions and ids and
// the force on the first; the branch vector is x1 - x2 at the minimum image of the atom frame's
// periodic box. Pair frames at timesteps without an atom frame are skipped (counted); an atom
// frame without a pair frame carries no contacts (the binner averages the contact stress over
// the frames that carry them).
#include <cmath>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "options.hpp"
#include "rheodem/core/vec.hpp"
#include "rheodem/io/dump_series.hpp"

namespace analyse {

struct Contact {  // analysis::ContactLike
  std::size_t i = 0;  // row of the first grain in the atom frame
  rheodem::Vec3 branch, force;
};

class ContactSource {
 public:
  explicit ContactSource(const Options& o) : series_(rheodem::io::expand_dump_paths({o.contacts})), names_(o.contact_columns) {}

  // The contacts at the atom frame of timestep `step` whose grain ids are `ids` (row order), or
  // nothing when the pair dumps have no frame at that step. lo/hi/periodic: the atom frame's box.
  std::optional<std::vector<Contact>> at(std::uint64_t step, const std::vector<std::uint64_t>& ids, const rheodem::Vec3& lo,
                                         const rheodem::Vec3& hi, const bool periodic[3]) {
    while (!done_) {
      if (!pending_) {
        rheodem::io::DumpFrame f;
        if (!series_.next(f)) {
          done_ = true;
          break;
        }
        pending_ = std::move(f);
        where_ = series_.where();
      }
      if (pending_->timestep < step) {  // no atom frame at this step
        ++unused_;
        pending_.reset();
        continue;
      }
      if (pending_->timestep > step) return std::nullopt;
      std::vector<Contact> c = contacts_of(*pending_, ids, lo, hi, periodic);
      pending_.reset();
      ++used_;
      return c;
    }
    return std::nullopt;
  }
  // Pair frames read but at no atom frame's timestep (those after the last atom frame included).
  std::size_t unused() {
    while (!done_) {
      if (pending_) ++unused_, pending_.reset();
      rheodem::io::DumpFrame f;
      if (!series_.next(f)) done_ = true;
      else pending_ = std::move(f);
    }
    return unused_;
  }
  std::size_t used() const { return used_; }
  const std::vector<std::string>& cut_off() const { return series_.cut_off(); }
  const std::vector<std::filesystem::path>& files() const { return series_.files(); }

 private:
  // Column c of the frame for each needed name: by the header's names where it names them all,
  // else by position from --contact-columns.
  std::vector<const std::vector<double>*> columns(const rheodem::io::DumpFrame& f) const {
    static const char* need[] = {"x1", "y1", "z1", "x2", "y2", "z2", "id1", "fx", "fy", "fz"};
    std::vector<const std::vector<double>*> out;
    bool named = true;
    for (const char* n : need) named &= f.has(n);
    if (named) {
      for (const char* n : need) out.push_back(f.column(n));
      return out;
    }
    if (f.columns.size() != names_.size())
      throw rheodem::io::DumpError(where_ + ": the pair dump has " + std::to_string(f.columns.size()) +
                                   " columns, and --contact-columns names " + std::to_string(names_.size()) +
                                   " (give --contact-columns in the order of its ITEM: ENTRIES)");
    for (const char* n : need)
      for (std::size_t k = 0; k < names_.size(); ++k)
        if (names_[k] == n) out.push_back(&f.values[k]);
    return out;
  }

  std::vector<Contact> contacts_of(const rheodem::io::DumpFrame& f, const std::vector<std::uint64_t>& ids,
                                   const rheodem::Vec3& lo, const rheodem::Vec3& hi, const bool periodic[3]) {
    if (!f.local)
      throw rheodem::io::DumpError(where_ + ": not a pair dump (dump local: ITEM: NUMBER OF ENTRIES, ITEM: ENTRIES)");
    const auto col = columns(f);
    if (row_.size() != ids.size() || ids_ != ids) {  // (the rows of an atom frame in sorted dumps rarely change)
      ids_ = ids;
      row_.clear();
      for (std::size_t r = 0; r < ids.size(); ++r) row_.emplace(ids[r], r);
    }
    std::vector<Contact> out(f.atoms);
    for (std::size_t e = 0; e < f.atoms; ++e) {
      const double id1 = (*col[6])[e];
      const auto it = id1 >= 0 && id1 == std::floor(id1) ? row_.find(static_cast<std::uint64_t>(id1)) : row_.end();
      if (it == row_.end())
        throw rheodem::io::DumpError(where_ + ", entry " + std::to_string(e + 1) + ": id1 = " + rheodem::detail::format_real(id1) +
                                     " is no grain of the atom frame at timestep " + std::to_string(f.timestep));
      out[e].i = it->second;
      for (int k = 0; k < 3; ++k) {
        double b = (*col[k])[e] - (*col[3 + k])[e];
        const double len = hi[k] - lo[k];
        if (periodic[k] && len > 0) b -= len * std::round(b / len);  // minimum image
        out[e].branch[k] = b;
        out[e].force[k] = (*col[7 + k])[e];
      }
    }
    return out;
  }

  rheodem::io::DumpSeries series_;
  std::vector<std::string> names_;
  std::optional<rheodem::io::DumpFrame> pending_;
  std::string where_;
  bool done_ = false;
  std::size_t used_ = 0, unused_ = 0;
  std::vector<std::uint64_t> ids_;
  std::unordered_map<std::uint64_t, std::size_t> row_;
};

}  // namespace analyse
