// The BSDF table: one row per Mitsuba 3 BSDF plugin Kiln reads.
#include <memory>

#include "render/bsdfs/bsdf.h"
#include "render/bsdfs/bump_map.h"
#include "render/bsdfs/conductor.h"
#include "render/bsdfs/dielectric.h"
#include "render/bsdfs/mask.h"
#include "render/bsdfs/normal_map.h"
#include "render/bsdfs/plastic.h"
#include "render/bsdfs/rough_dielectric.h"
#include "render/bsdfs/rough_plastic.h"
#include "render/bsdfs/thin_dielectric.h"
#include "render/scene/scene_xml.h"

namespace kiln {

namespace {

const ParameterSpec kSpecularReflectance = {"specular_reflectance", "rgb or texture", "1", ">= 0",
                                            "scales the specular reflection"};

const std::vector<ParameterSpec> kConductorParameters = {
    {"material", "string", "none",
     "none (a perfect mirror) or one of Mitsuba 3's presets (Au, Ag, Al, Cu, Cr, ...; "
     "docs/scenes.md lists them)",
     "Mitsuba's conductor name"},
    {"eta", "rgb or texture", "0", ">= 0", "real part of the complex index of refraction"},
    {"k", "rgb or texture", "1", ">= 0", "imaginary part (absorption) of the index of refraction"},
    kSpecularReflectance};

const std::vector<ParameterSpec> kPerturbedNormalParameters = {
    {"use_shadowing_function", "boolean", "true", "",
     "soften the shadow terminator with Estevez et al.'s shadowing term (Mitsuba's default)"},
    {"flip_invalid_normals", "boolean", "true", "true",
     "mirror normals the ray would see from behind"}};

// `textured`: each alpha may be a texture and alpha_u may differ from alpha_v
// (roughconductor, roughdielectric; not roughplastic, whose coating tables
// are built for one isotropic alpha, as Mitsuba's).
std::vector<ParameterSpec> microfacetParameters(bool textured) {
  const std::string type = textured ? "float or texture" : "float";
  const std::string range = textured ? "(0, 4]; a texture's luminance in [0, 4]" : "(0, 4]";
  const std::string pair = "give both or neither; not with alpha";
  return {
      {"distribution", "string", "beckmann", "beckmann, ggx", "microfacet distribution"},
      {"alpha", type, "0.1", range, "roughness (the distribution's width)"},
      {"alpha_u", type, "alpha", textured ? range + "; " + pair : "= alpha_v; " + pair,
       "roughness along the surface's u direction (dp/du)"},
      {"alpha_v", type, "alpha", textured ? range + "; " + pair : "= alpha_u; " + pair,
       "roughness across it"},
      {"sample_visible", "boolean", "true", "true", "sample visible normals (Kiln always does)"}};
}

ParameterSpec ior(const std::string& name, const std::string& def, const std::string& what) {
  return {name, "float or medium name", def, "> 0",
          "index of refraction " + what + " (a number or a name such as bk7, water, air)"};
}

// What plastic and roughplastic share.
std::vector<ParameterSpec> plasticParameters(const std::string& specularType) {
  return {ior("int_ior", "polypropylene", "of the coating"),
          ior("ext_ior", "air", "outside"),
          {"diffuse_reflectance", "rgb or texture", "0.5", "[0, 1]", "the base's albedo"},
          {"specular_reflectance", specularType, "1", ">= 0", "scales the specular reflection"},
          {"nonlinear", "boolean", "false", "",
           "account for the base's internal scattering colour shift (Mitsuba's nonlinear)"}};
}

}  // namespace

const PluginTable<BSDFFactory>& bsdfTable() {
  static const PluginTable<BSDFFactory> table(
      "BSDF type",
      {
          {{"diffuse",
            "Lambertian reflection",
            {{"reflectance", "rgb or texture", "0.5", "[0, 1]", "the albedo"}}},
           createDiffuse},
          {{"twosided", "one or two nested BSDFs, seen from either side", {}}, createTwoSided},
          {{"conductor", "a smooth mirror with complex-IOR Fresnel", kConductorParameters},
           [](const PluginNode& node) { return createConductor(node, false); }},
          {{"roughconductor", "Beckmann or GGX microfacets over a conductor",
            withParameters(kConductorParameters, microfacetParameters(true))},
           [](const PluginNode& node) { return createConductor(node, true); }},
          {{"dielectric",
            "smooth Fresnel reflection and refraction",
            {ior("int_ior", "bk7", "inside"),
             ior("ext_ior", "air", "outside"),
             kSpecularReflectance,
             {"specular_transmittance", "rgb or texture", "1", ">= 0", "scales the refraction"}}},
           createDielectric},
          {{"roughdielectric",
            "Beckmann or GGX microfacets over a dielectric interface: rough reflection and "
            "refraction",
            withParameters({ior("int_ior", "bk7", "inside"),
                            ior("ext_ior", "air", "outside"),
                            kSpecularReflectance,
                            {"specular_transmittance", "rgb or texture", "1", ">= 0",
                             "scales the refraction"}},
                           microfacetParameters(true))},
           createRoughDielectric},
          {{"thindielectric",
            "a thin dielectric sheet: Fresnel reflection, straight transmission",
            {ior("int_ior", "bk7", "of the sheet"),
             ior("ext_ior", "air", "outside"),
             kSpecularReflectance,
             {"specular_transmittance", "rgb or texture", "1", ">= 0", "scales the transmission"}}},
           createThinDielectric},
          {{"plastic", "a dielectric coating (delta reflection) over a diffuse base",
            plasticParameters("rgb or texture")},
           createPlastic},
          {{"bumpmap", "the nested BSDF shaded with the normal a height texture implies",
            withParameters(
                {{"(texture)", "texture", "", "one nested texture", "the height field (luminance)"},
                 {"(bsdf)", "bsdf", "", "one nested BSDF", "what is bumped"},
                 {"scale", "float", "1", "", "multiplies the height's gradient"}},
                kPerturbedNormalParameters)},
           createBumpMap},
          {{"normalmap",
            "the nested BSDF shaded with the tangent-space normal an RGB texture holds",
            withParameters({{"normalmap", "texture", "", "a raw bitmap",
                             "rgb = (n + 1) / 2 in the shading frame (s along dp/du)"},
                            {"(bsdf)", "bsdf", "", "one nested BSDF", "what is shaded"}},
                           kPerturbedNormalParameters)},
           createNormalMap},
          {{"mask",
            "the nested BSDF where an opacity texture says the surface is; every ray is "
            "alpha-tested (cut-outs, their shadows)",
            {{"opacity", "float or texture", "0.5", "[0, 1]",
              "probability that the surface is there (a texture's luminance)"},
             {"(bsdf)", "bsdf", "", "one nested BSDF", "what is there"}}},
           createMask},
          {{"roughplastic",
            "a rough dielectric coating (Beckmann or GGX microfacets) over a diffuse base",
            withParameters(plasticParameters("rgb or texture"), microfacetParameters(false))},
           createRoughPlastic},
      });
  return table;
}

std::shared_ptr<BSDF> createBSDF(const PluginNode& node) {
  std::shared_ptr<BSDF> result = bsdfTable().find(node.type, node.file, node.line).create(node);
  node.checkAllRead();
  return result;
}

}  // namespace kiln
