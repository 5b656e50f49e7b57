// `kiln farm`: a render as Slurm jobs. `submit` writes one job script per step
// into a folder and submits them with sbatch: per round an array job of N
// shards (kiln render --shard I/N) and a merge job that depends on it
// (afterok, killed if a shard fails); between rounds the merge job also runs
// kiln adapt, and the next round's shards render their share of its sample
// map. `status` reports each step from the outputs and scontrol; `resubmit`
// submits only what is missing. The steps are the CLI stages, so the farm's
// image is bitwise one machine's (see kiln merge).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "pipeline/defines.h"
#include "pipeline/film_state.h"
#include "reconstruct/filters/filter_io.h"
#include "render/core/error.h"
#include "render/core/progress.h"
#include "render/io/image_io.h"
#include "render/scene/scene.h"
#include "tools/commands.h"
#include "tools/option_groups.h"

namespace kiln::cli {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct FarmConfig {
  std::string kiln, scene, output, dir, filter, cache;
  std::vector<std::string> renderArgs, filterParams, sbatchArgs;
  int shards = 1, rounds = 1, spp = 0, threads = 1;
  bool buildCache = false;
};

struct SubmitArgs {
  FarmConfig c;
  std::vector<std::string> defines;
  std::string integrator, sampler;
  int64_t seed = -1;
  bool force = false;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

std::string joinQuoted(const std::vector<std::string>& args) {
  std::string s;
  for (const std::string& a : args) {
    if (!s.empty()) s += ' ';
    s += quote(a);
  }
  return s;
}

// One step of the run: the cache build, a round's shards or its merge.
struct Step {
  std::string kind;  // "cache", "shards", "merge"
  int round = 0;
  std::string name() const {
    return kind == "cache" ? std::string("cache")
                           : kind + std::string("-r") + std::to_string(round);
  }
};

std::vector<Step> stepsOf(const FarmConfig& c) {
  std::vector<Step> s;
  if (c.buildCache) s.push_back({"cache", 0});
  for (int r = 1; r <= c.rounds; ++r) {
    s.push_back({"shards", r});
    s.push_back({"merge", r});
  }
  return s;
}

std::string inDir(const FarmConfig& c, const std::string& name) {
  return (fs::path(c.dir) / name).string();
}
std::string shardOutput(const FarmConfig& c, int round, const std::string& index) {
  return inDir(c, std::string("r") + std::to_string(round) + "-shard-" + index + ".exr");
}
// A round's merged film; the last round's is the output unless a filter runs.
std::string mergedOutput(const FarmConfig& c, int round) {
  if (round == c.rounds && c.filter.empty()) return c.output;
  return inDir(c, std::string("r") + std::to_string(round) + ".exr");
}
std::string mapOutput(const FarmConfig& c, int round) {
  return inDir(c, std::string("r") + std::to_string(round) + "-map.exr");
}
std::string cacheFile(const FarmConfig& c) {
  return c.buildCache ? inDir(c, "cache.kic") : c.cache;
}
// Samples per pixel of the first round; each later one adds to spp * r / R.
int firstRoundSpp(const FarmConfig& c) {
  return std::max(1, c.spp / c.rounds);
}

bool shardDone(const FarmConfig& c, int round, int i) {
  const std::string o = shardOutput(c, round, std::to_string(i));
  return fs::exists(o) && fs::exists(filmStatePath(o));
}

bool stepDone(const FarmConfig& c, const Step& s) {
  if (s.kind == "cache") return fs::exists(cacheFile(c));
  if (s.kind == "shards") {
    for (int i = 0; i < c.shards; ++i)
      if (!shardDone(c, s.round, i)) return false;
    return true;
  }
  if (!fs::exists(mergedOutput(c, s.round))) return false;
  if (s.round < c.rounds) return fs::exists(mapOutput(c, s.round));
  return fs::exists(c.output);
}

// The cache step: the cache build takes the scene, -D and --seed, not the
// render's sampler or integrator.
std::string cacheScript(const FarmConfig& c, const std::string& kiln) {
  std::vector<std::string> a = {"cache", "build", c.scene};
  for (size_t i = 0; i + 1 < c.renderArgs.size(); i += 2)
    if (c.renderArgs[i] == "-D" || c.renderArgs[i] == "--seed")
      a.insert(a.end(), {c.renderArgs[i], c.renderArgs[i + 1]});
  for (const std::string& x :
       {std::string("--spp"), std::to_string(c.spp), std::string("--threads"),
        std::to_string(c.threads), std::string("-o"), cacheFile(c)})
    a.push_back(x);
  return kiln + " " + joinQuoted(a) + "\n";
}

// A round's shards: one render per array index $I, continuing the last
// round's merged film by its sample map after the first round.
std::string shardsScript(const FarmConfig& c, const Step& s, const std::string& kiln) {
  std::vector<std::string> a = {"render", c.scene};
  a.insert(a.end(), c.renderArgs.begin(), c.renderArgs.end());
  for (const std::string& x :
       {std::string("-q"), std::string("--spp"), std::to_string(firstRoundSpp(c)),
        std::string("--threads"), std::to_string(c.threads)})
    a.push_back(x);
  if (!cacheFile(c).empty()) a.insert(a.end(), {"--cache", cacheFile(c)});
  if (s.round > 1)
    a.insert(a.end(), {"--accumulate", mergedOutput(c, s.round - 1), "--sample-map",
                       mapOutput(c, s.round - 1)});
  std::ostringstream o;
  o << "I=\"$SLURM_ARRAY_TASK_ID\"\n"
    << kiln << " " << joinQuoted(a) << " --shard \"$I/" << c.shards << "\" -o "
    << quote(inDir(c, std::string("r") + std::to_string(s.round) + "-shard-")) << "\"$I.exr\"\n";
  return o.str();
}

// A round's merge, then the next round's sample map, or after the last
// round the reconstruction (when a filter is asked for).
std::string mergeScript(const FarmConfig& c, const Step& s, const std::string& kiln) {
  std::vector<std::string> a = {"merge"};
  if (s.round > 1) a.push_back(mergedOutput(c, s.round - 1));
  for (int i = 0; i < c.shards; ++i) a.push_back(shardOutput(c, s.round, std::to_string(i)));
  a.insert(a.end(), {"-o", mergedOutput(c, s.round)});
  std::string out = kiln + " " + joinQuoted(a) + "\n";
  if (s.round < c.rounds) {
    const double budget = double(c.spp) * (s.round + 1) / c.rounds;
    out += kiln + " " +
           joinQuoted({"adapt", mergedOutput(c, s.round), "--budget", std::to_string(budget), "-o",
                       mapOutput(c, s.round)}) +
           "\n";
  } else if (!c.filter.empty()) {
    std::vector<std::string> r = {"reconstruct", mergedOutput(c, s.round), "--filter", c.filter};
    for (const std::string& p : c.filterParams) r.insert(r.end(), {"--param", p});
    r.insert(r.end(), {"-o", c.output});
    out += kiln + " " + joinQuoted(r) + "\n";
  }
  return out;
}

// The shell commands of a step; in a shard's, $I is the array index.
std::string scriptOf(const FarmConfig& c, const Step& s) {
  std::ostringstream o;
  o << "#!/bin/bash\n# kiln farm: " << s.name() << " of " << quote(c.scene) << "\n"
    << "set -euo pipefail\n";
  const std::string kiln = quote(c.kiln);
  if (s.kind == "cache")
    o << cacheScript(c, kiln);
  else if (s.kind == "shards")
    o << shardsScript(c, s, kiln);
  else
    o << mergeScript(c, s, kiln);
  return o.str();
}

std::string run(const std::string& cmd, int* status = nullptr) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) throw Error("cannot run " + cmd);
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
  const int rc = pclose(p);
  if (status) *status = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  return out;
}

json toJson(const FarmConfig& c) {
  return {{"version", 1},
          {"kiln", c.kiln},
          {"scene", c.scene},
          {"output", c.output},
          {"dir", c.dir},
          {"filter", c.filter},
          {"cache", c.cache},
          {"renderArgs", c.renderArgs},
          {"filterParams", c.filterParams},
          {"sbatchArgs", c.sbatchArgs},
          {"shards", c.shards},
          {"rounds", c.rounds},
          {"spp", c.spp},
          {"threads", c.threads},
          {"buildCache", c.buildCache}};
}

std::string farmFile(const std::string& dir) {
  return (fs::path(dir) / "farm.json").string();
}

struct FarmState {
  FarmConfig c;
  json jobs = json::object();  // step name -> [job ids, oldest first]
};

FarmState readFarm(const std::string& dir) {
  const std::string path = farmFile(dir);
  std::ifstream in(path);
  if (!in) throw Error(path, 0, "cannot open it; is " + dir + " a folder kiln farm submit wrote?");
  json j;
  try {
    in >> j;
    FarmState s;
    FarmConfig& c = s.c;
    if (j.at("version").get<int>() != 1) throw Error(path, 0, "is of another version");
    c.kiln = j.at("kiln");
    c.scene = j.at("scene");
    c.output = j.at("output");
    c.dir = j.at("dir");
    c.filter = j.at("filter");
    c.cache = j.at("cache");
    c.renderArgs = j.at("renderArgs").get<std::vector<std::string>>();
    c.filterParams = j.at("filterParams").get<std::vector<std::string>>();
    c.sbatchArgs = j.at("sbatchArgs").get<std::vector<std::string>>();
    c.shards = j.at("shards");
    c.rounds = j.at("rounds");
    c.spp = j.at("spp");
    c.threads = j.at("threads");
    c.buildCache = j.at("buildCache");
    s.jobs = j.at("jobs");
    return s;
  } catch (const json::exception& e) {
    throw Error(path, 0, std::string("is damaged: ") + e.what());
  }
}

void writeFarm(const FarmState& s) {
  json j = toJson(s.c);
  j["jobs"] = s.jobs;
  writeTextFile(farmFile(s.c.dir), j.dump(2) + "\n");
}

// Submits every step not yet done, from the first missing one on, each
// depending on the one before, and records the job ids.
void submitMissing(FarmState& s) {
  const FarmConfig& c = s.c;
  fs::create_directories(fs::path(c.dir) / "logs");
  std::string previous;  // the job the next one waits for
  bool started = false;
  for (const Step& step : stepsOf(c)) {
    if (!started && stepDone(c, step)) continue;
    started = true;
    const std::string script = inDir(c, step.name() + ".sh");
    writeTextFile(script, scriptOf(c, step));
    std::string cmd = std::string("sbatch --parsable --job-name=") + quote("kiln-" + step.name());
    if (step.kind == "shards") {
      std::string list;
      for (int i = 0; i < c.shards; ++i)
        if (!shardDone(c, step.round, i))
          list.append(list.empty() ? "" : ",").append(std::to_string(i));
      cmd += " --array=" + list + " --output=" + quote(inDir(c, "logs/" + step.name() + "-%a.log"));
    } else {
      cmd += " --output=" + quote(inDir(c, "logs/" + step.name() + ".log"));
    }
    cmd += " --cpus-per-task=" + std::to_string(c.threads);
    if (!previous.empty())
      cmd += " --dependency=afterok:" + previous + " --kill-on-invalid-dep=yes";
    for (const std::string& a : c.sbatchArgs) cmd.append(" ").append(quote(a));
    cmd.append(" ").append(quote(script));
    int rc = 0;
    std::string out = run(cmd, &rc);
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    const std::string id = out.substr(0, out.find(';'));
    if (rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
      writeFarm(s);  // what was submitted so far stays on record
      throw Error(
          "sbatch failed for the " + step.name() + " step: " + out +
          (previous.empty() ? "" : " (earlier steps were submitted; see kiln farm status)"));
    }
    s.jobs[step.name()].push_back(id);
    std::printf("kiln farm: %s: job %s\n", step.name().c_str(), id.c_str());
    previous = id;
  }
  writeFarm(s);
  if (!started) std::printf("kiln farm: nothing to submit; %s is complete\n", c.output.c_str());
}

// Job states by scontrol, per array task ("" for a plain job); empty when the
// job is unknown (finished long ago, or no Slurm here).
std::map<std::string, std::string> jobStates(const std::string& id) {
  std::map<std::string, std::string> states;
  int rc = 0;
  const std::string out = run("scontrol -o show job " + id, &rc);
  if (rc != 0) return states;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    auto field = [&](const std::string& key) {
      const size_t p = line.find(" " + key + "=");
      if (p == std::string::npos) return std::string();
      const size_t b = p + key.size() + 2;
      return line.substr(b, line.find(' ', b) - b);
    };
    const std::string state = field("JobState");
    if (!state.empty()) states[field("ArrayTaskId")] = state;
  }
  return states;
}

bool failedState(const std::string& s) {
  return s == "FAILED" || s == "CANCELLED" || s == "TIMEOUT" || s == "NODE_FAIL" ||
         s == "OUT_OF_MEMORY" || s == "BOOT_FAIL" || s == "DEADLINE" || s == "PREEMPTED";
}

bool activeState(const std::string& s) {
  return s == "PENDING" || s == "RUNNING" || s == "CONFIGURING" || s == "COMPLETING" ||
         s == "SUSPENDED" || s == "REQUEUED" || s == "RESIZING";
}

// Failed: a job failed and none of the run's is still pending or running (a
// merge waiting on a failed shard is cancelled: --kill-on-invalid-dep).
struct FarmReport {
  bool complete = false, failed = false, failing = false;
  int shardsDone = 0, shardsTotal = 0;
  std::string text;
};

FarmReport report(const FarmState& s) {
  const FarmConfig& c = s.c;
  FarmReport r;
  bool active = false;
  std::ostringstream o;
  for (const Step& step : stepsOf(c)) {
    const bool done = stepDone(c, step);
    std::string states;
    bool failed = false;
    if (s.jobs.contains(step.name()) && !done) {
      const std::string id = s.jobs[step.name()].back();
      std::map<std::string, int> count;
      for (const auto& [task, state] : jobStates(id)) {
        ++count[state];
        failed = failed || failedState(state);
        active = active || activeState(state);
      }
      states = " (job " + id;
      for (const auto& [state, n] : count)
        states += ", " + (step.kind == "shards" ? std::to_string(n) + " " : "") + state;
      states += ")";
    }
    if (step.kind == "shards") {
      int n = 0;
      for (int i = 0; i < c.shards; ++i) n += shardDone(c, step.round, i);
      r.shardsDone += n;
      r.shardsTotal += c.shards;
      o << "  " << step.name() << ": " << n << "/" << c.shards << " shards done" << states << "\n";
    } else {
      o << "  " << step.name() << ": "
        << (done                           ? "done"
            : s.jobs.contains(step.name()) ? "not done"
                                           : "not submitted")
        << states << "\n";
    }
    r.failing = r.failing || (failed && !done);
  }
  r.failed = r.failing && !active;
  r.complete = stepDone(c, stepsOf(c).back());
  r.text = o.str();
  return r;
}

void runSubmit(SubmitArgs a) {
  FarmConfig& c = a.c;
  if (c.shards < 1) throw Error("--shards must be at least 1");
  c.scene = fs::absolute(c.scene).string();
  if (!fs::exists(c.scene)) throw Error(c.scene, 0, "cannot open the scene");
  c.output = fs::absolute(c.output).string();
  checkWritable(c.output);
  if (c.dir.empty()) c.dir = c.output + ".farm";
  c.dir = fs::absolute(c.dir).string();
  if (fs::exists(farmFile(c.dir)) || fs::exists(c.output)) {
    if (!a.force)
      throw Error((fs::exists(farmFile(c.dir)) ? c.dir + " already holds a farm run"
                                               : c.output + " exists") +
                  "; pass --force to start over (removing both), kiln farm resubmit " + c.dir +
                  " to finish that run, or choose another -o/--dir");
    fs::remove_all(c.dir);
    fs::remove(c.output);
    removeFilmState(c.output);
  }
  if (c.kiln.empty()) c.kiln = fs::read_symlink("/proc/self/exe").string();
  if (!c.filter.empty()) createFilter(c.filter);  // an unknown name fails now
  if (!c.cache.empty()) c.cache = fs::absolute(c.cache).string();
  if (c.buildCache && !c.cache.empty())
    throw Error("--cache uses a cache already built; --irradiance-cache builds one; use one");
  for (const auto& [k, v] : parseDefines(a.defines)) {
    c.renderArgs.push_back("-D");
    c.renderArgs.push_back(k + "=" + v);
  }
  if (!a.integrator.empty())
    c.renderArgs.insert(c.renderArgs.end(), {"--integrator", a.integrator});
  if (!a.sampler.empty()) c.renderArgs.insert(c.renderArgs.end(), {"--sampler", a.sampler});
  if (a.seed >= 0) c.renderArgs.insert(c.renderArgs.end(), {"--seed", std::to_string(a.seed)});
  if (c.spp == 0) {
    SceneOverrides ov;
    ov.defines = parseDefines(a.defines);
    c.spp = Scene::load(c.scene, ov)->spp();  // also checks the scene before submitting
  }
  if (c.rounds > c.spp)
    throw Error("--rounds " + std::to_string(c.rounds) + " exceeds --spp " + std::to_string(c.spp) +
                "; each round needs at least one sample per pixel");
  fs::create_directories(c.dir);
  FarmState s;
  s.c = c;
  submitMissing(s);
  std::printf(
      "kiln farm: %d shards x %d rounds, %d spp -> %s\nkiln farm: follow it with: kiln farm status "
      "%s\n",
      c.shards, c.rounds, c.spp, c.output.c_str(), c.dir.c_str());
}

struct StatusArgs {
  std::string dir;
  bool wait = false;
  double timeout = 0;
};

void runStatus(const StatusArgs& a) {
  const FarmState s = readFarm(a.dir);
  const auto start = std::chrono::steady_clock::now();
  const bool terminal = Progress::stderrIsTerminal();
  FarmReport r = report(s);
  while (a.wait && !r.complete && !r.failed) {
    const double t =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (a.timeout > 0 && t > a.timeout) break;
    if (terminal)
      std::fprintf(stderr, "\rkiln farm: %d/%d shards done, %.0f s", r.shardsDone, r.shardsTotal,
                   t);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    r = report(s);
  }
  if (a.wait && terminal) std::fprintf(stderr, "\n");
  std::printf("kiln farm: %s -> %s\n%s", a.dir.c_str(), s.c.output.c_str(), r.text.c_str());
  if (r.complete) {
    std::printf("kiln farm: complete: %s\n", s.c.output.c_str());
  } else if (r.failed) {
    throw Error("the farm run failed (see " + s.c.dir + "/logs); " + s.c.output +
                " was not written. Submit the missing work again with: kiln farm resubmit " +
                s.c.dir);
  } else if (r.failing) {
    std::printf("kiln farm: failing: a job failed; the others are still running\n");
  } else if (a.wait) {
    throw Error("the farm run did not finish within --timeout " + std::to_string(a.timeout) + " s");
  } else {
    std::printf("kiln farm: running\n");
  }
}

void runResubmit(const std::string& dir) {
  FarmState s = readFarm(dir);
  const FarmReport r = report(s);
  // Refuse while any job of the run may still produce output.
  for (const auto& [step, ids] : s.jobs.items())
    for (const auto& [task, state] : jobStates(ids.back().get<std::string>()))
      if (activeState(state))
        throw Error("job " + ids.back().get<std::string>() + " (" + step + ") is still " + state +
                    "; wait for it or cancel it with scancel, then resubmit");
  if (r.complete) {
    std::printf("kiln farm: nothing to resubmit; %s is complete\n", s.c.output.c_str());
    return;
  }
  submitMissing(s);
}

}  // namespace

void addFarmCommand(CLI::App& app) {
  CLI::App* farm = app.add_subcommand(
      "farm",
      "Render on a Slurm cluster: shards as an sbatch array job, merged (and adapted between "
      "rounds) by dependent jobs; the image is bitwise one machine's. Needs sbatch and "
      "scontrol on PATH and a folder every node sees.");
  farm->require_subcommand(1);

  const auto [s, sub] = addCommand<SubmitArgs>(
      *farm, "submit", "Write the job scripts into --dir and submit them; prints the job ids");
  s->add_option("scene", sub->c.scene, "Scene file (Mitsuba 3 XML)")->required();
  addOutputOption(s, sub->c.output, "The final EXR");
  s->add_option("--shards", sub->c.shards, "Shards per round (array tasks)")
      ->required()
      ->check(CLI::Range(1, 100000));
  s->add_option("--rounds", sub->c.rounds,
                "Rounds: the first uniform at spp/R, each later one adding samples where kiln "
                "adapt estimates the error, up to spp (default 1)")
      ->check(CLI::Range(1, 64));
  s->add_option("--spp", sub->c.spp,
                "Average samples per pixel of the whole run (default: the "
                "scene's)")
      ->check(CLI::Range(1, 1 << 24));
  s->add_option("--filter", sub->c.filter, "Reconstruct the merged film with this filter");
  s->add_option("--param", sub->c.filterParams, "Parameter key=value for --filter (repeatable)");
  addDefinesOption(s, sub->defines);
  s->add_option("--integrator", sub->integrator, "Estimator (see kiln render --help)");
  s->add_option("--sampler", sub->sampler, "Sample pattern (see kiln render --help)");
  addSeedOption(s, sub->seed);
  s->add_option("--cache", sub->c.cache,
                "Every shard reads this irradiance cache (kiln cache build)");
  s->add_flag("--irradiance-cache", sub->c.buildCache,
              "Build the irradiance cache once in a first job; every shard then reads it");
  s->add_option("--threads", sub->c.threads,
                "Threads per shard, and the CPUs each job asks Slurm for (default 1)")
      ->check(CLI::Range(1, 1024));
  s->add_option("--dir", sub->c.dir, "Folder for scripts, shards, logs (default: OUT.exr.farm)");
  s->add_option("--sbatch", sub->c.sbatchArgs,
                "Pass this option to every sbatch, e.g. --sbatch=--partition=render (repeatable)");
  s->add_option("--kiln", sub->c.kiln, "The kiln binary the jobs run (default: this one)");
  s->add_flag("--force", sub->force, "Start over: remove an earlier run's --dir and output");
  s->callback([sub] { runSubmit(*sub); });

  const auto [t, st] = addCommand<StatusArgs>(
      *farm, "status",
      "Report each step of a run: shards done, job states, the output; exits 1 when a job "
      "failed");
  t->add_option("dir", st->dir, "The run's folder (OUT.exr.farm)")->required();
  t->add_flag("--wait", st->wait, "Wait until the run completes or fails");
  t->add_option("--timeout", st->timeout, "With --wait: give up after this many seconds")
      ->check(CLI::PositiveNumber);
  t->callback([st] { runStatus(*st); });

  auto dir = std::make_shared<std::string>();
  CLI::App* r = farm->add_subcommand(
      "resubmit",
      "Submit again only what a failed run lacks: its missing shards, then the steps after them");
  r->add_option("dir", *dir, "The run's folder (OUT.exr.farm)")->required();
  r->callback([dir] { runResubmit(*dir); });
}

}  // namespace kiln::cli
