// rheodem-analyse: the incline's analysis on anyone's LAMMPS/LIGGGHTS trajectories. Reads a dump
// series (io/dump_series.hpp) frame by frame and writes the incline's profiles.csv, summary.json,
// msd.csv, vacf.csv and slabs_microscopic.csv, and its plots. Every input error (a flag, a
// missing column, a bad frame) ends the program with status 2 before anything is written:
// the outputs are written only after the last frame has been read. See docs/foreign-dumps.md.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "../common/plots.hpp"
#include "accumulate.hpp"
#include "contacts.hpp"
#include "options.hpp"
#include "report.hpp"
#include "rheodem/io/atomic_file.hpp"
#include "rheodem/io/directory_lock.hpp"
#include "rheodem/io/dump_series.hpp"
#include "rheodem/io/progress.hpp"

namespace fs = std::filesystem;
using namespace rheodem;

namespace {
constexpr const char* kProgram = "rheodem-analyse";

int input_error(const std::string& why, bool see_help = false) {
  std::fprintf(stderr, "%s: error: %s%s\nnothing written\n", kProgram, why.c_str(), see_help ? "\n(see rheodem-analyse --help)" : "");
  return 2;
}

// A directory holding results is written into only with --overwrite.
std::string refuse(const fs::path& out, bool overwrite) {
  std::error_code ec;
  if (!overwrite && fs::exists(out / "summary.json", ec))
    return out.string() + " already holds results (summary.json); choose another --out or pass --overwrite";
  return "";
}
}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  analyse::Options o;
  try {
    o = analyse::parse(args);
  } catch (const std::exception& e) {
    return input_error(e.what(), true);
  }
  if (o.version) {
    std::printf("%s (rheodem) %s\n", kProgram, std::string(rheodem::version).c_str());
    return 0;
  }
  if (o.help) {
    std::fputs(analyse::usage().c_str(), stdout);
    return 0;
  }
  const fs::path out = o.out;
  if (const std::string why = refuse(out, o.overwrite); !why.empty()) return input_error(why);

  std::optional<analyse::ContactSource> contacts;
  std::optional<analyse::Accumulator> acc;
  analyse::Layout layout;
  analyse::InputInfo info;
  try {
    io::DumpSeries series(io::expand_dump_paths(o.dumps));
    for (const auto& f : series.files()) info.files.push_back(f.string());
    io::DumpFrame f;
    if (!series.next(f))
      return input_error(info.files.front() + ": holds no " +
                         (series.cut_off().empty() ? std::string("frame") : "complete frame (" + series.cut_off().front() + ")"));
    layout = analyse::inspect(f, o, series.where());
    info.columns = f.columns;
    info.atoms = f.atoms;
    info.first_step = f.timestep;
    if (!o.contacts.empty()) {
      if (!layout.id) throw io::DumpError(series.where() + ": --contacts needs an id column in the atom dump (pairs name grains by id)");
      contacts.emplace(o);
      for (const auto& c : contacts->files()) info.contact_files.push_back(c.string());
    }
    acc.emplace(o, layout, contacts ? &*contacts : nullptr);
    acc->add(f, series.where());
    // frames of a dump have about equal sizes: the first one's size estimates their number
    const double per_frame = static_cast<double>(std::max<std::uintmax_t>(1, series.bytes_read()));
    io::ProgressBar bar(o.quiet);
    bar.begin("analyse", static_cast<std::uint64_t>(static_cast<double>(series.total_bytes()) / per_frame + 0.5), f.atoms, 1);
    while (series.next(f)) {
      acc->add(f, series.where());
      info.last_step = f.timestep;
      bar.update(series.frames(), acc->times().back(),
                 "frame " + std::to_string(series.frames()) + ", " + std::to_string(series.bytes_read() >> 20) + " of " +
                     std::to_string(series.total_bytes() >> 20) + " MiB");
    }
    bar.finish(acc->times().back(), std::to_string(series.frames()) + " frames");
    if (series.frames() == 1) info.last_step = info.first_step;
    info.frames = series.frames();
    info.repeats = series.repeats();
    info.cut_off = series.cut_off();
    // a run killed while writing its dump: the frames before the cut are the trajectory
    for (const auto& why : info.cut_off)
      std::fprintf(stderr, "%s: warning: a frame cut off by the end of its file is skipped: %s\n", kProgram, why.c_str());
    if (contacts) {
      info.contact_frames_unused = contacts->unused();
      for (const auto& why : contacts->cut_off())
        std::fprintf(stderr, "%s: warning: a pair-dump frame cut off by the end of its file is skipped: %s\n", kProgram, why.c_str());
      if (info.contact_frames_unused > 0)
        std::fprintf(stderr, "%s: note: %zu pair-dump frame(s) at no atom frame's timestep skipped\n", kProgram,
                     info.contact_frames_unused);
    }
    if (info.repeats > 0)
      std::fprintf(stderr, "%s: note: %zu frame(s) repeating the previous frame's timestep skipped\n", kProgram, info.repeats);
  } catch (const io::DumpError& e) {
    return input_error(e.what());
  } catch (const ParameterError& e) {
    return input_error(e.what(), true);
  } catch (const std::exception& e) {
    return input_error(e.what());
  }

  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return input_error("cannot create --out " + out.string() + ": " + ec.message());
  analyse::Unavailable missing;
  try {
    io::DirectoryLock lock(out);
    // under the lock: no other run writes here between the check and these writes
    if (const std::string why = refuse(out, o.overwrite); !why.empty()) return input_error(why);
    if (!fs::remove(out / "summary.json", ec) && ec) throw io::OutputError("cannot remove the previous summary.json: " + ec.message());
    io::write_file_atomic(out / "config.toml",
                          cli::run_file(o, analyse::flags(),
                                        "# rheodem-analyse (rheodem " + std::string(rheodem::version) +
                                            ") run file: every option of the analysis in this directory, defaults included.\n"
                                            "# rheodem-analyse --config config.toml --out OTHER runs it again; flags given with "
                                            "--config override it.\n"));
    missing = analyse::write_outputs(out, o, *acc, layout, info);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", kProgram, e.what());
    return 1;
  }
  for (const auto& [key, why] : missing) std::fprintf(stderr, "%s: not computed: %s: %s\n", kProgram, key.c_str(), why.c_str());
  std::fprintf(stderr, "outputs in %s: profiles.csv summary.json msd.csv vacf.csv slabs_microscopic.csv\n", out.c_str());
  if (o.plots) plots::draw(kProgram, out);
  return 0;
}
