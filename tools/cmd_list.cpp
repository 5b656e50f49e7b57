// `kiln list`: every kind of plugin, each plugin with what it is and its
// parameters, read from the plugin tables themselves.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "reconstruct/adaptive/error_estimate.h"
#include "reconstruct/filters/filter.h"
#include "reconstruct/metrics/metrics.h"
#include "render/bsdfs/bsdf.h"
#include "render/core/error.h"
#include "render/core/plugin_table.h"
#include "render/film/rfilter.h"
#include "render/integrators/integrator.h"
#include "render/lights/emitter.h"
#include "render/samplers/sampler.h"
#include "render/shapes/shape.h"
#include "render/textures/texture.h"
#include "tools/commands.h"

namespace kiln::cli {

namespace {

struct PluginKind {
  std::string name, where;
  std::vector<PluginDoc> plugins;
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const PluginDoc& p : plugins) out.push_back(p.name);
    return out;
  }
};

std::vector<PluginKind> pluginKinds() {
  return {
      {"integrators", "<integrator type=...> or --integrator", integratorTable().docs()},
      {"samplers", "<sampler type=...> or --sampler", samplerTable().docs()},
      {"bsdfs", "<bsdf type=...>", bsdfTable().docs()},
      {"shapes", "<shape type=...>", shapeTable().docs()},
      {"emitters", "<emitter type=...>", emitterTable().docs()},
      {"textures", "<texture type=...>", textureTable().docs()},
      {"rfilters", "<rfilter type=...> or --rfilter", pixelFilterTable().docs()},
      {"filters", "kiln reconstruct --filter, with --param name=value", filterDocs()},
  };
}

void printPlugin(const PluginDoc& p) {
  std::printf("  %-16s %s\n", p.name.c_str(), p.summary.c_str());
  int width = 0;
  for (const ParameterSpec& s : p.parameters) width = std::max(width, int(s.name.size()));
  for (const ParameterSpec& s : p.parameters) {
    std::string type = s.type + ", default " + s.defaultValue;
    if (!s.range.empty()) type += ", " + s.range;
    std::printf("      %-*s  %s (%s)\n", width, s.name.c_str(), s.description.c_str(),
                type.c_str());
  }
}

void runList(const std::string& kind, const std::string& plugin) {
  const std::vector<PluginKind> kinds = pluginKinds();
  std::vector<std::string> kindNames;
  for (const PluginKind& k : kinds) kindNames.push_back(k.name);
  if (kind.empty()) {
    for (const PluginKind& k : kinds)
      std::printf("%-12s %s\n", k.name.c_str(), joinNames(k.names()).c_str());
    std::printf("%-12s %s\n", "estimators", joinNames(errorEstimatorNames()).c_str());
    std::printf("%-12s %s\n", "metrics", joinNames(metricNames()).c_str());
    std::printf("\nRun `kiln list KIND` for each plugin's parameters.\n");
    return;
  }
  for (const PluginKind& k : kinds) {
    if (k.name != kind) continue;
    if (!plugin.empty()) {
      for (const PluginDoc& p : k.plugins)
        if (p.name == plugin) return printPlugin(p);
      throw Error(unknownNameMessage(kind.substr(0, kind.size() - 1), plugin, k.names()));
    }
    std::printf("%s (%s):\n", k.name.c_str(), k.where.c_str());
    for (const PluginDoc& p : k.plugins) printPlugin(p);
    return;
  }
  throw Error(unknownNameMessage("kind of plugin", kind, kindNames));
}

}  // namespace

void addListCommand(CLI::App& app) {
  auto kind = std::make_shared<std::string>();
  auto plugin = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "list",
      "List the plugins Kiln has (integrators, samplers, bsdfs, shapes, emitters, textures, "
      "rfilters, filters) with their parameters, defaults and ranges");
  cmd->add_option("kind", *kind,
                  "Which kind to list in full (e.g. bsdfs); all kinds by name if "
                  "omitted");
  cmd->add_option("plugin", *plugin, "Only this plugin of that kind (e.g. diffuse)");
  cmd->callback([kind, plugin] { runList(*kind, *plugin); });
}

}  // namespace kiln::cli
