#include "io/pipeline.hpp"

#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "aerosol/aerosol.hpp"
#include "analysis/metrics.hpp"
#include "analysis/spect.hpp"
#include "analysis/tallies.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/mpi.hpp"
#include "core/progress.hpp"
#include "core/timer.hpp"
#include "flow/breathing.hpp"
#include "flow/solve_flow.hpp"
#include "geometry/build_subject.hpp"
#include "io/deposition_output.hpp"
#include "io/deposition_vtk.hpp"
#include "io/report.hpp"
#include "io/vtk.hpp"
#include "io/subject_output.hpp"
#include "particles/track.hpp"
#include "tree/build_tree.hpp"

namespace lungdose::io {

namespace fs = std::filesystem;

namespace {

double peak_memory_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // ru_maxrss is in kilobytes on Linux
}

/// The seeding windows of the breathing manoeuvre, with what the mouth-throat filter needs.
std::vector<aerosol::BreathForFilter> breaths_of(const flow::FlowOptions& opts) {
  const flow::BreathingPattern pattern(opts.breathing);
  std::vector<aerosol::BreathForFilter> out;
  for (const auto& w : pattern.inhalations()) {
    aerosol::BreathForFilter b;
    b.inhalation_start = w.start;
    b.inhalation_end = w.end;
    b.mean_inspiratory_flow = pattern.mean_flow(w.start, w.end);
    b.tidal_volume = pattern.volume(w.end) - pattern.volume(w.start);
    out.push_back(b);
  }
  LD_CHECK_INPUT(!out.empty(), "breathing: the breathing pattern has no inhalation, so no aerosol is inhaled");
  return out;
}

/// Particles [begin, end) of a set, keeping their global ids.
aerosol::InhaledParticles slice(const aerosol::InhaledParticles& all, std::uint64_t begin, std::uint64_t end) {
  aerosol::InhaledParticles s;
  aerosol::InhaledRecord::for_each_pair(s, all, [&](auto& w, const auto& v) {
    w.assign(v.begin() + std::ptrdiff_t(begin), v.begin() + std::ptrdiff_t(end));
  });
  s.density = all.density;
  s.first_id = all.first_id + begin;
  return s;
}

/// Outcomes of a slice of particles [begin, end) serialised for gathering across ranks.
std::vector<char> pack(const particles::Outcomes& o) {
  std::vector<char> buf;
  buf.reserve(o.size() * particles::OutcomeRecord::item_bytes);
  particles::OutcomeRecord::for_each(o, [&buf](const auto& v) {
    const char* p = reinterpret_cast<const char*>(v.data());
    buf.insert(buf.end(), p, p + v.size() * sizeof(v[0]));
  });
  return buf;
}

void unpack_append(const char*& p, std::size_t n, particles::Outcomes& o) {
  particles::OutcomeRecord::for_each(o, [&p, n](auto& v) {
    const std::size_t old = v.size();
    v.resize(old + n);
    std::memcpy(reinterpret_cast<char*>(v.data() + old), p, n * sizeof(v[0]));
    p += n * sizeof(v[0]);
  });
}

/// FNV-1a over every outcome array in pack() order (the bytes rank 0 gathers), without copying them.
std::uint64_t outcome_hash(const particles::Outcomes& o) {
  Fnv1a f;
  particles::OutcomeRecord::for_each(o, [&f](const auto& v) { f.data(v); });
  return f.h;
}

/// trajectories.vtp: one polyline (as line segments) per recorded particle, with time and id per point.
void write_trajectories(const fs::path& path, const particles::Trajectories& t) {
  PolyData poly;
  poly.points = t.position;
  std::vector<float> time(t.time.begin(), t.time.end());
  std::vector<std::int32_t> id(t.position.size(), 0), place(t.place.begin(), t.place.end());
  for (std::size_t k = 0; k < t.size(); ++k)
    for (auto i = t.offset[k]; i < t.offset[k + 1]; ++i) {
      id[std::size_t(i)] = std::int32_t(t.particle[k]);
      if (i + 1 < t.offset[k + 1]) poly.lines.push_back({std::int32_t(i), std::int32_t(i + 1)});
    }
  poly.point_data.push_back({"time_s", 1, std::move(time)});
  poly.point_data.push_back({"particle", 1, std::move(id)});
  poly.point_data.push_back({"place", 1, std::move(place)});
  write_vtp(path.string(), poly);
}

constexpr std::size_t kOutcomeBytes = particles::OutcomeRecord::item_bytes;

}  // namespace

nlohmann::json run_pipeline(const config::CaseConfig& cfg, LastStage last, const RunInfo& info) {
  const bool split = info.split_particles && mpi::size() > 1;
  const bool root = !split || mpi::is_root();  // the rank that writes files
  const fs::path out(info.out_dir);
  if (root) ensure_directory(out);
  nlohmann::json manifest;
  manifest["lungdose_version"] = LUNGDOSE_VERSION;
  manifest["command"] = info.command;
  manifest["case"]["name"] = cfg.run.name;
  manifest["case"]["file"] = cfg.source_file;
  manifest["case"]["as_written"] = cfg.as_written;
  manifest["case"]["resolved_si"] = cfg.resolved_si;
  manifest["seed"] = cfg.run.seed;
  manifest["threads"] = info.threads;
  manifest["ranks"] = split ? mpi::size() : 1;
  auto& timings = manifest["timings_s"];
  Stopwatch total;
  auto finish = [&]() {
    timings["total"] = total.seconds();
    manifest["peak_memory_MB"] = peak_memory_mb();
    if (root) write_file_atomic(out / "summary.json", manifest.dump(2) + "\n");
    return manifest;
  };

  // Stage 1: subject.
  Stopwatch sw;
  const auto subject = geometry::build_subject(cfg.subject);
  timings["subject"] = sw.seconds();
  manifest["subject"] = subject_json(subject);
  if (root) write_subject_outputs(info.out_dir, subject);
  spdlog::info("subject: {:.0f} mL of lung ({}) in {:.2f} s", manifest["subject"]["total_volume_mL"].get<double>(),
               cfg.as_written["subject"]["source"].get<std::string>(), timings["subject"].get<double>());
  if (last == LastStage::Subject) return finish();

  // Stage 2: airway tree.
  sw = Stopwatch();
  tree::TreeStats tstats;
  const auto airways = tree::build_tree(subject, cfg.tree, cfg.run.seed, &tstats);
  timings["tree"] = sw.seconds();
  manifest["tree"] = tree::tree_stats_json(airways, tstats, subject);
  if (root) {
    write_file_atomic(out / "tree_stats.json", manifest["tree"].dump(2) + "\n");
    write_file_atomic(out / "tree_generations.csv", tree::tree_generations_csv(airways));
    write_file_atomic(out / "tree_orders.csv", tree::tree_orders_csv(airways));
  }
  spdlog::info("tree: {} airways, {} alveolar clusters in {:.2f} s", airways.airway_count(), airways.cluster_count(),
               timings["tree"].get<double>());
  const analysis::DepositionReport no_deposition;
  if (last == LastStage::Tree) {
    if (root) {
      write_vtp((out / "tree.vtp").string(), tree_polydata(airways, no_deposition, nullptr));
      write_vtp((out / "clusters.vtp").string(), clusters_polydata(airways, no_deposition));
    }
    return finish();
  }

  // Stage 3: airflow.
  sw = Stopwatch();
  flow::FlowReport freport;
  const auto flow_opts = flow::load_flow_files(cfg.flow, airways.cluster_count());
  const auto flow = flow::solve_flow(airways, subject, flow_opts, &freport);
  timings["flow"] = sw.seconds();
  manifest["flow"] = flow::flow_summary_json(flow, freport);
  if (root) {
    write_file_atomic(out / "flow_summary.json", manifest["flow"].dump(2) + "\n");
    write_file_atomic(out / "flow.csv", flow::flow_csv(flow));
  }
  spdlog::info("flow: {} steps, {:.0f} mL inhaled, peak trachea pressure {:.2f} cmH2O in {:.2f} s", flow.steps(),
               manifest["flow"]["tidal_volume_mL"].get<double>(),
               manifest["flow"]["peak_trachea_pressure_cmH2O"].get<double>(), timings["flow"].get<double>());
  if (last == LastStage::Flow) {
    if (root) {
      write_vtp((out / "tree.vtp").string(), tree_polydata(airways, no_deposition, &flow));
      write_vtp((out / "clusters.vtp").string(), clusters_polydata(airways, no_deposition, &flow));
    }
    return finish();
  }

  // Stage 4: aerosol.
  sw = Stopwatch();
  const std::uint64_t pseed = cfg.particles.seed ? cfg.particles.seed : cfg.run.seed;
  const auto breaths = breaths_of(flow_opts);
  const auto all = aerosol::make_particles(cfg.aerosol, cfg.particles.seeding_rate, breaths, pseed, cfg.particles.count);
  timings["aerosol"] = sw.seconds();

  // Stage 5: particles. With MPI, each rank tracks a contiguous block of particle ids; random streams
  // are keyed by the global id, so the gathered outcomes equal a single process's bit for bit.
  sw = Stopwatch();
  LD_CHECK_INPUT(!split || all.size() >= std::size_t(mpi::size()),
                 "mpirun -np {}: more ranks than particles ({}); use fewer ranks or more particles (particles.count)",
                 mpi::size(), all.size());
  std::uint64_t begin = 0, end = all.size();
  mpi::block_range(all.size(), mpi::rank(), mpi::size(), begin, end);
  particles::TrackReport treport;
  particles::Outcomes outcomes;
  if (!split) {
    outcomes = particles::track_particles(airways, flow, all, cfg.particles, subject.gravity, pseed, &treport);
  } else {
    const auto mine = slice(all, begin, end);
    const auto local = particles::track_particles(airways, flow, mine, cfg.particles, subject.gravity, pseed, &treport);
    const auto bytes = mpi::gather_bytes(pack(local));
    if (root) {
      const char* p = bytes.data();
      for (int r = 0; r < mpi::size(); ++r) {
        std::uint64_t b = 0, e = 0;
        mpi::block_range(all.size(), r, mpi::size(), b, e);
        unpack_append(p, e - b, outcomes);
      }
      LD_ASSERT(std::size_t(p - bytes.data()) == all.size() * kOutcomeBytes, "gathered outcome bytes");
    }
  }
  timings["particles"] = split ? mpi::max_all(sw.seconds()) : sw.seconds();
  manifest["particles"] = {{"count", all.size()},
                           {"mouth_throat_count", all.mouth_throat_count()},
                           {"tracked", treport.tracked},
                           {"particle_steps", treport.particle_steps()},
                           {"steps_per_second", treport.steps_per_second},
                           {"bifurcation_model", treport.bifurcation_model},
                           {"step_cap_hits", treport.step_cap_hits},
                           {"ranks", split ? mpi::size() : 1}};
  spdlog::info("particles: {} inhaled, {} past the mouth-throat, tracked in {:.2f} s", all.size(), treport.tracked,
               timings["particles"].get<double>());
  if (!root) return manifest;

  // Stage 6: analysis and outputs.
  sw = Stopwatch();
  const auto dep = analysis::analyse_deposition(subject, airways, outcomes, cfg.analysis);
  analysis::check_mass_balance(dep);
  const auto spect = analysis::simulate_spect(subject, airways, outcomes, cfg.analysis);
  auto dj = deposition_json(dep);
  for (auto& [k, v] : dj.items()) manifest[k] = v;
  // Every regional fraction by its reference-data name (for studies and comparisons with measurements).
  for (const auto& name : analysis::region_names()) {
    const auto f = analysis::predicted_fraction(dep, name);
    manifest["regions"][name] = f && std::isfinite(*f) ? nlohmann::json(*f) : nlohmann::json(nullptr);
  }
  manifest["outcome_hash"] = fmt::format("{:016x}", outcome_hash(outcomes));
  write_deposition_tables(out, dep, airways);
  write_deposition_vtk(out, airways, dep, outcomes, &flow);
  write_spect_images(out, spect);
  // Trajectories are recorded on the rank that tracked the particle; written for single-process runs.
  if (outcomes.trajectories.size() > 0) write_trajectories(out / "trajectories.vtp", outcomes.trajectories);
  ReportInputs rin;
  rin.case_info = {{"name", cfg.run.name}, {"source_file", cfg.source_file}, {"seed", cfg.run.seed},
                   {"version", LUNGDOSE_VERSION}, {"threads", info.threads}, {"timings_s", timings},
                   {"config", cfg.as_written}};
  rin.subject = &subject;
  rin.tree = &airways;
  rin.flow = &flow;
  rin.deposition = &dep;
  write_report((out / "report.html").string(), report_data(rin));
  timings["analysis"] = sw.seconds();
  if (!info.quiet) std::fputs(terminal_summary(dep).c_str(), stdout);
  return finish();
}

}  // namespace lungdose::io
