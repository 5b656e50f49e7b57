// BSDF sampling against the densities the integrators use for MIS: chi-squared
// goodness of fit (significance 1e-3 per case) at several incident angles,
// roughness 0.05-0.5, both distributions; pdf/eval/weight consistency,
// reciprocity and energy.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "render/bsdfs/conductor.h"
#include "render/bsdfs/conductor_presets.h"
#include "render/bsdfs/dielectric.h"
#include "render/bsdfs/fresnel.h"
#include "render/bsdfs/plastic.h"
#include "render/bsdfs/rough_dielectric.h"
#include "render/bsdfs/rough_plastic.h"
#include "render/bsdfs/thin_dielectric.h"
#include "render/core/hash.h"
#include "render/core/warp.h"
#include "tests/direction_chi2.h"
#include "tests/render_helpers.h"
#include "tests/stats.h"

namespace kiln::test {
namespace {

float rnd(size_t i, int k) {
  return toUnitFloat(hash4(77, i, uint64_t(k), 0));
}

Vec3 fromAngle(float degrees) {
  const float t = degrees * kPi / 180;
  return {std::sin(t), 0, std::cos(t)};
}

// The chi-squared p-value of b's sampled directions from wo against its pdf
// (300000 samples; directions binned over the sphere from cos theta = zMin,
// each bin integrated on a subdiv x subdiv grid); delta samples, whose
// mass the pdf leaves out, are dropped with skipDelta.
double samplingPValue(const BSDF& b, const Vec3& wo, double zMin, int subdiv, int& dof,
                      bool skipDelta = false) {
  DirectionChi2 t;
  t.zMin = zMin;
  t.subdiv = subdiv;
  return t.pValue(
      300000,
      [&](size_t i, Vec3& d) {
        BSDFSample s;
        if (!b.sample(wo, rnd(i, 0), {rnd(i, 1), rnd(i, 2)}, s) || (skipDelta && s.delta))
          return false;
        d = s.wi;
        return true;
      },
      [&](const Vec3& d) { return double(b.pdf(wo, d)); }, &dof);
}

// Gold-like complex IOR, as in the veach scenes.
const Color kEta(0.200438f, 0.924033f, 1.10221f), kK(3.91295f, 2.45285f, 2.14219f);

struct RoughCase {
  Microfacet::Type type;
  float alpha, theta;
};

void PrintTo(const RoughCase& c, std::ostream* os) {
  *os << (c.type == Microfacet::Type::GGX ? "ggx" : "beckmann") << " alpha=" << c.alpha
      << " theta=" << c.theta;
}

std::string roughCaseName(const testing::TestParamInfo<RoughCase>& i) {
  return std::string(i.param.type == Microfacet::Type::GGX ? "ggx" : "beckmann") + "_a" +
         std::to_string(int(i.param.alpha * 100)) + "_theta" + std::to_string(int(i.param.theta));
}

class RoughConductor : public testing::TestWithParam<RoughCase> {
 protected:
  RoughConductorBSDF bsdf() const {
    return RoughConductorBSDF(Microfacet(GetParam().type, GetParam().alpha),
                              ConductorTints(kEta, kK, Color(1)));
  }
};

TEST_P(RoughConductor, SamplingFitsThePdf) {
  const RoughConductorBSDF bo = bsdf();
  const BSDF& b = bo;
  const Vec3 wo = fromAngle(GetParam().theta);
  int dof = 0;
  const double p = samplingPValue(b, wo, 0, 48, dof);
  EXPECT_GT(p, 1e-3) << "dof " << dof;
}

TEST_P(RoughConductor, WeightIsEvalOverPdfAndReciprocal) {
  const RoughConductorBSDF bo = bsdf();
  const BSDF& b = bo;
  const Vec3 wo = fromAngle(GetParam().theta);
  double albedo = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    BSDFSample s;
    if (!b.sample(wo, rnd(size_t(i), 0), {rnd(size_t(i), 1), rnd(size_t(i), 2)}, s)) continue;
    const Color f = b.eval(wo, s.wi);
    const float pdf = b.pdf(wo, s.wi);
    ASSERT_GT(pdf, 0);
    EXPECT_NEAR(pdf, s.pdf, 1e-3f * pdf);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(f[c] / pdf, s.weight[c], 2e-3f * s.weight[c] + 1e-6f);
      // f(wo, wi) = f(wi, wo): eval carries cos(wi), so divide it out.
      const float fwd = f[c] / s.wi.z, rev = b.eval(s.wi, wo)[c] / wo.z;
      EXPECT_NEAR(fwd, rev, 1e-3f * fwd + 1e-6f);
    }
    albedo += s.weight[1];
  }
  EXPECT_LE(albedo / n, 1.0);
}

INSTANTIATE_TEST_SUITE_P(Cases, RoughConductor,
                         testing::Values(RoughCase{Microfacet::Type::Beckmann, 0.05f, 10},
                                         RoughCase{Microfacet::Type::Beckmann, 0.2f, 45},
                                         RoughCase{Microfacet::Type::Beckmann, 0.5f, 80},
                                         RoughCase{Microfacet::Type::Beckmann, 0.5f, 20},
                                         RoughCase{Microfacet::Type::Beckmann, 0.1f, 70},
                                         RoughCase{Microfacet::Type::GGX, 0.05f, 30},
                                         RoughCase{Microfacet::Type::GGX, 0.2f, 60},
                                         RoughCase{Microfacet::Type::GGX, 0.5f, 5},
                                         RoughCase{Microfacet::Type::GGX, 0.5f, 85}),
                         roughCaseName);

// A white rough conductor (F = 1) loses energy only to masking: its
// directional albedo is at most 1 and, for a smooth-ish lobe at normal
// incidence, close to it.
TEST(RoughConductorEnergy, WhiteAlbedoAtMostOne) {
  for (auto type : {Microfacet::Type::Beckmann, Microfacet::Type::GGX})
    for (float alpha : {0.05f, 0.3f, 1.0f})
      for (float theta : {0.0f, 60.0f, 85.0f}) {
        RoughConductorBSDF bo(Microfacet(type, alpha),
                              ConductorTints(Color(0), Color(1), Color(1)));
        const BSDF& b = bo;
        const Vec3 wo = fromAngle(theta);
        Welford w;
        for (int i = 0; i < 50000; ++i) {
          BSDFSample s;
          const bool ok = b.sample(wo, 0, {rnd(size_t(i), 1), rnd(size_t(i), 2)}, s);
          w.add(ok ? s.weight[0] : 0.0);
        }
        // One-sided at 1e-3: the albedo may not exceed 1 by more than noise.
        EXPECT_LE(w.mean, 1 + normalCritical(2e-3) * std::sqrt(w.varianceOfMean()))
            << "alpha " << alpha << " theta " << theta;
        if (alpha <= 0.05f && theta == 0) {
          EXPECT_GT(w.mean, 0.99);
        }
      }
}

TEST(SmoothConductor, WhiteMirrorReflectsEverything) {
  SmoothConductorBSDF bo(ConductorTints(Color(0), Color(1), Color(1)));
  const BSDF& b = bo;
  for (float theta : {0.0f, 30.0f, 89.0f}) {
    BSDFSample s;
    const Vec3 wo = fromAngle(theta);
    ASSERT_TRUE(b.sample(wo, 0.5f, {0.5f, 0.5f}, s));
    EXPECT_TRUE(s.delta);
    EXPECT_NEAR(s.weight.x, 1, 1e-6);
    EXPECT_NEAR(s.wi.x, -wo.x, 1e-6);
    EXPECT_NEAR(s.wi.z, wo.z, 1e-6);
  }
  // Gold at normal incidence: ((n-1)^2 + k^2) / ((n+1)^2 + k^2).
  const Color F = fresnelConductor(1, kEta, kK);
  for (int c = 0; c < 3; ++c) {
    const float n = kEta[c], k = kK[c];
    EXPECT_NEAR(F[c], ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k), 1e-5);
  }
}

// The smooth dielectric: reflection chosen with probability F (binomial z-test
// at 1e-3 over the 4 angles x 2 sides, Sidak), Snell's law, radiance scaling,
// and R + T = 1 for a lossless interface.
TEST(Dielectric, FresnelSnellAndRadianceScaling) {
  const float eta = 1.5f;
  DielectricBSDF bo(eta, Color(1), Color(1));
  const BSDF& b = bo;
  const double zc = normalCritical(sidak(1e-3, 8));
  for (float side : {1.0f, -1.0f})
    for (float theta : {0.0f, 30.0f, 60.0f, 80.0f}) {
      Vec3 wo = fromAngle(theta);
      wo.z *= side;
      const DielectricFresnel f = fresnelDielectric(wo.z, eta);
      const int n = 40000;
      int reflected = 0;
      for (int i = 0; i < n; ++i) {
        BSDFSample s;
        ASSERT_TRUE(b.sample(wo, rnd(size_t(i), 0), {0, 0}, s));
        EXPECT_TRUE(s.delta);
        if (s.wi.z * wo.z > 0) {
          ++reflected;
          EXPECT_NEAR(s.weight.x, 1, 1e-6);
          EXPECT_NEAR(s.pdf, f.F, 1e-6);
        } else {
          // Snell: eta_i sin_i = eta_t sin_t; radiance scales by (eta_i / eta_t)^2.
          const float sinI = std::sqrt(1 - wo.z * wo.z), sinT = std::sqrt(1 - s.wi.z * s.wi.z);
          EXPECT_NEAR(sinI, sinT * f.etaIT, 1e-5);
          EXPECT_NEAR(s.weight.x, f.etaTI * f.etaTI, 1e-5);
          EXPECT_NEAR(s.pdf, 1 - f.F, 1e-6);
          EXPECT_NEAR(length(s.wi), 1, 1e-5);
        }
      }
      const double pHat = double(reflected) / n;
      const double sd = std::sqrt(std::max(f.F * (1 - f.F), 1e-12f) / n);
      if (f.F < 1) {
        EXPECT_LT(std::abs(pHat - f.F) / sd, zc) << "theta " << theta << " side " << side;
      } else {
        EXPECT_EQ(reflected, n);  // total internal reflection
      }
    }
  // Beyond the critical angle inside the glass everything reflects.
  EXPECT_EQ(fresnelDielectric(-std::cos(60 * kPi / 180), eta).F, 1.0f);
  // Normal incidence: ((eta - 1) / (eta + 1))^2 = 0.04.
  EXPECT_NEAR(fresnelDielectric(1, eta).F, 0.04f, 1e-6);
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// Plastic: the diffuse part's sampling against its pdf (the delta lobe's share
// is the mass the pdf leaves out), weights, and energy (albedo <= 1 for a white
// base), at significance 1e-3 per angle.
TEST(Plastic, SamplingFitsThePdfAndConservesEnergy) {
  PlasticBSDF bo(std::make_shared<ConstantTexture>(Color(1, 0.6f, 0.2f)), Color(1), 1.49f, false);
  const BSDF& b = bo;
  for (float theta : {5.0f, 50.0f, 85.0f}) {
    const Vec3 wo = fromAngle(theta);
    int dof = 0;
    const double p = samplingPValue(b, wo, 0, DirectionChi2().subdiv, dof, true);
    EXPECT_GT(p, 1e-3) << "theta " << theta;
    Welford albedo;
    for (size_t i = 0; i < 50000; ++i) {
      BSDFSample s;
      if (!b.sample(wo, rnd(i, 0), {rnd(i, 1), rnd(i, 2)}, s)) {
        albedo.add(0);
        continue;
      }
      if (!s.delta) {
        EXPECT_NEAR(s.weight.x, b.eval(wo, s.wi).x / s.pdf, 1e-3f * s.weight.x);
      }
      albedo.add(s.weight.x);
    }
    EXPECT_LE(albedo.mean, 1 + normalCritical(2e-3) * std::sqrt(albedo.varianceOfMean()))
        << "theta " << theta;
  }
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// int eval(wo, wi) dwi (channel 0) by the midpoint rule on n cosines x 2n
// azimuths (dw = dcos dphi).
double hemisphereIntegral(const BSDF& b, const Vec3& wo, int n) {
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double mu = (i + 0.5) / n, s = std::sqrt(1 - mu * mu);
    for (int j = 0; j < 2 * n; ++j) {
      const double phi = M_PI * (j + 0.5) / n;
      sum += b.eval(wo, Vec3(float(s * std::cos(phi)), float(s * std::sin(phi)), float(mu))).x;
    }
  }
  return sum * (1.0 / n) * (M_PI / n);
}

// Roughplastic: its sampling against its pdf (chi-squared at 1e-3 per case),
// weight = eval / pdf, reciprocity of eval / cos, and energy (a white base's
// albedo at most 1, one-sided z at 1e-3, and equal to eval's quadrature
// within 4 sigma plus the rule's error), over both distributions, alpha
// 0.05-0.8, linear and nonlinear, incident angles 5-85 degrees.
class RoughPlastic : public testing::TestWithParam<RoughCase> {
 protected:
  RoughPlasticBSDF bsdf(Color diffuse, bool nonlinear) const {
    return RoughPlasticBSDF(Microfacet(GetParam().type, GetParam().alpha), 1.5f,
                            std::make_shared<ConstantTexture>(diffuse),
                            std::make_shared<ConstantTexture>(Color(1)), nonlinear);
  }
};

TEST_P(RoughPlastic, SamplingFitsThePdf) {
  const RoughPlasticBSDF bo = bsdf(Color(0.8f, 0.5f, 0.2f), false);
  const BSDF& b = bo;
  const Vec3 wo = fromAngle(GetParam().theta);
  int dof = 0;
  const double p = samplingPValue(b, wo, 0, 48, dof);
  EXPECT_GT(p, 1e-3) << "dof " << dof;
}

TEST_P(RoughPlastic, WeightIsEvalOverPdfReciprocalAndAtMostOne) {
  for (bool nonlinear : {false, true}) {
    const RoughPlasticBSDF bo = bsdf(Color(1), nonlinear);
    const BSDF& b = bo;
    const Vec3 wo = fromAngle(GetParam().theta);
    Welford albedo;
    for (size_t i = 0; i < 40000; ++i) {
      BSDFSample s;
      if (!b.sample(wo, rnd(i, 0), {rnd(i, 1), rnd(i, 2)}, s)) {
        albedo.add(0);
        continue;
      }
      const Color f = b.eval(wo, s.wi);
      const float pdf = b.pdf(wo, s.wi);
      ASSERT_GT(pdf, 0);
      EXPECT_NEAR(pdf, s.pdf, 1e-4f * pdf);
      EXPECT_NEAR(f.x / pdf, s.weight.x, 1e-3f * s.weight.x + 1e-6f);
      const float fwd = f.x / s.wi.z, rev = b.eval(s.wi, wo).x / wo.z;
      EXPECT_NEAR(fwd, rev, 1e-3f * fwd + 1e-6f);
      albedo.add(s.weight.x);
    }
    EXPECT_LE(albedo.mean, 1 + normalCritical(1e-3) * std::sqrt(albedo.varianceOfMean()))
        << (nonlinear ? "nonlinear" : "linear");
    // The same albedo by quadrature of eval over (cos theta, phi), at two
    // resolutions whose difference bounds the rule's error: the sampling's
    // mean must agree within that plus 4 sigma.
    const double q1 = hemisphereIntegral(b, wo, 200), q2 = hemisphereIntegral(b, wo, 400);
    EXPECT_NEAR(albedo.mean, q2, 4 * std::sqrt(albedo.varianceOfMean()) + std::abs(q2 - q1))
        << (nonlinear ? "nonlinear" : "linear");
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, RoughPlastic,
                         testing::Values(RoughCase{Microfacet::Type::Beckmann, 0.05f, 10},
                                         RoughCase{Microfacet::Type::Beckmann, 0.3f, 60},
                                         RoughCase{Microfacet::Type::Beckmann, 0.8f, 85},
                                         RoughCase{Microfacet::Type::GGX, 0.05f, 45},
                                         RoughCase{Microfacet::Type::GGX, 0.1f, 5},
                                         RoughCase{Microfacet::Type::GGX, 0.3f, 75},
                                         RoughCase{Microfacet::Type::GGX, 0.8f, 30}),
                         roughCaseName);

// As alpha goes to 0 the coating's integrals go to the smooth interface's:
// T(mu) = 1 - F(mu), and R_int to Mitsuba's hemispherical average of the
// internal Fresnel reflectance, 2 x the mean of F(mu, 1/eta) mu over the
// table's 64 cosines. At alpha = 1e-3 the lobe itself still differs from a
// mirror by up to 4e-4 (T) and 5e-4 (R_int), measured; the tolerance is 1e-3.
TEST(RoughPlasticCoating, NearlySmoothCoatingIsFresnel) {
  const float eta = 1.5f;
  for (auto type : {Microfacet::Type::Beckmann, Microfacet::Type::GGX}) {
    const auto c = roughCoating(Microfacet(type, 1e-3f), eta);
    for (float mu : {0.05f, 0.3f, 0.6f, 0.9f, 1.0f})
      EXPECT_NEAR(c->transmittanceAt(mu), 1 - fresnelDielectric(mu, eta).F, 1e-3f) << mu;
    double r = 0;
    const int n = 64;
    for (int i = 0; i < n; ++i) {
      const float mu = std::max(1e-6f, float(i) / (n - 1));
      r += 2 * fresnelDielectric(mu, 1 / eta).F * mu / n;
    }
    EXPECT_NEAR(c->internalReflectance, r, 1e-3) << int(type);
  }
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// Thindielectric: reflection chosen with the sheet's R = 2F / (1 + F)
// (binomial z-test at 1e-3 over 4 angles x 2 sides, Sidak), mirror and
// straight-through directions, weights 1 for a white sheet.
TEST(ThinDielectric, ReflectsTwoFOverOnePlusFAndPassesTheRest) {
  ThinDielectricBSDF bo(1.5f, Color(1), Color(1));
  const BSDF& b = bo;
  const double zc = normalCritical(sidak(1e-3, 8));
  for (float side : {1.0f, -1.0f})
    for (float theta : {0.0f, 40.0f, 70.0f, 88.0f}) {
      Vec3 wo = fromAngle(theta);
      wo.z *= side;
      const float F = fresnelDielectric(std::abs(wo.z), 1.5f).F, R = 2 * F / (1 + F);
      EXPECT_NEAR(bo.reflectance(wo.z), R, 1e-6f);
      const int n = 40000;
      int reflected = 0;
      for (int i = 0; i < n; ++i) {
        BSDFSample s;
        ASSERT_TRUE(b.sample(wo, rnd(size_t(i), 0), {0, 0}, s));
        EXPECT_TRUE(s.delta);
        EXPECT_EQ(s.weight.x, 1.0f);
        if (s.wi.z * wo.z > 0) {
          ++reflected;
          EXPECT_EQ(s.wi.x, -wo.x);
        } else {
          EXPECT_EQ(s.wi.x, -wo.x);
          EXPECT_EQ(s.wi.z, -wo.z);
        }
      }
      const double sd = std::sqrt(R * (1 - R) / n);
      EXPECT_LT(std::abs(double(reflected) / n - R) / sd, zc) << theta << " " << side;
    }
}

// A lossless sheet inside a uniformly emitting sphere reflects and passes
// light that is 1 from every direction: every pixel is exactly 1 (each
// path's one choice sees radiance 1 with weight 1), for every integrator
// that renders delta BSDFs; 1e-6 leaves room for float rounding only.
TEST(ThinDielectric, ALosslessSheetInAUniformLightFieldIsInvisible) {
  auto scene = sceneFromString(R"(<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="60"/>
<transform name="to_world"><lookat origin="0,0,0" target="0,0,-1" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
<rfilter type="box"/></film></sensor>
<shape type="rectangle"><transform name="to_world"><scale value="5"/><translate z="-1"/></transform>
<bsdf type="thindielectric"/></shape>
<shape type="sphere"><float name="radius" value="10"/><boolean name="flip_normals" value="true"/>
<bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
<emitter type="area"><rgb name="radiance" value="1"/></emitter></shape></scene>)");
  for (const char* integrator : {"path", "nee", "bdpt"}) {
    const Film film = renderScene(*scene, integrator, 16, 2, 5);
    for (int y = 0; y < film.height(); ++y)
      for (int x = 0; x < film.width(); ++x)
        ASSERT_NEAR(film.pixel(x, y).mean[0], 1.0, 1e-6) << integrator << " " << x << " " << y;
  }
}

// A named conductor is its preset's eta and k: gold's mirror under a white
// sky renders bitwise as the same conductor with the preset's values given
// as <rgb>, smooth and rough. The presets are plausible metals: at normal
// incidence gold reflects red most and blue least, copper likewise, silver
// and aluminium above 0.85 in every channel.
TEST(ConductorPresets, ANamedMaterialIsItsPresetsIndex) {
  auto scene = [](const std::string& bsdf) {
    return sceneFromString(R"(<scene version="3.0.0">
<sensor type="perspective"><float name="fov" value="60"/>
<transform name="to_world"><lookat origin="0,0,1" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="6"/><integer name="height" value="6"/></film></sensor>
<shape type="rectangle">)" +
                           bsdf + R"(</shape>
<shape type="sphere"><float name="radius" value="10"/><boolean name="flip_normals" value="true"/>
<bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
<emitter type="area"><rgb name="radiance" value="1"/></emitter></shape></scene>)");
  };
  const ConductorPreset* au = findConductorPreset("Au");
  ASSERT_NE(au, nullptr);
  for (const std::string type : {"conductor", "roughconductor"}) {
    const std::string named =
        "<bsdf type=\"" + type + "\"><string name=\"material\" value=\"Au\"/></bsdf>";
    // %.9g: the preset's floats exactly.
    char eta[96], k[96];
    std::snprintf(eta, sizeof eta, "%.9g, %.9g, %.9g", au->eta.x, au->eta.y, au->eta.z);
    std::snprintf(k, sizeof k, "%.9g, %.9g, %.9g", au->k.x, au->k.y, au->k.z);
    const std::string given = "<bsdf type=\"" + type + "\"><rgb name=\"eta\" value=\"" + eta +
                              "\"/><rgb name=\"k\" value=\"" + k + "\"/></bsdf>";
    const Film a = renderScene(*scene(named), "path", 4, 2, 3);
    const Film b = renderScene(*scene(given), "path", 4, 2, 3);
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x)
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(a.pixel(x, y).mean[c], b.pixel(x, y).mean[c]) << type << " " << x << " " << y;
    EXPECT_GT(a.pixel(3, 3).mean[0], a.pixel(3, 3).mean[2]) << type << ": gold is not blue";
  }
  auto f0 = [](const char* name) {
    const ConductorPreset* p = findConductorPreset(name);
    EXPECT_NE(p, nullptr) << name;
    return p ? fresnelConductor(1, p->eta, p->k) : Color(0);
  };
  for (const char* warm : {"Au", "Cu"}) {
    const Color F = f0(warm);
    EXPECT_GT(F.x, F.y) << warm;
    EXPECT_GT(F.y, F.z) << warm;
  }
  for (const char* white : {"Ag", "Al"}) {
    const Color F = f0(white);
    for (int c = 0; c < 3; ++c) EXPECT_GT(F[c], 0.85f) << white << " " << c;
  }
  EXPECT_EQ(findConductorPreset("gold"), nullptr);
  EXPECT_EQ(conductorPresetNames().size(), 71u);
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// Roughdielectric from both sides: sampling against its pdf over the whole
// sphere (chi-squared at 1e-3 per case), weight = eval / pdf, reflection
// reciprocal; the importance-transport weight (weight x adjointScale) at
// most 1 per sample, since a sample loses only to masking.
struct RoughGlassCase {
  Microfacet::Type type;
  float alpha, theta, side;
};

void PrintTo(const RoughGlassCase& c, std::ostream* os) {
  *os << (c.type == Microfacet::Type::GGX ? "ggx" : "beckmann") << " alpha=" << c.alpha
      << " theta=" << c.theta << (c.side > 0 ? " outside" : " inside");
}

class RoughDielectric : public testing::TestWithParam<RoughGlassCase> {
 protected:
  RoughDielectricBSDF bsdf() const {
    return RoughDielectricBSDF(Microfacet(GetParam().type, GetParam().alpha), 1.5f, Color(1),
                               Color(1));
  }
  Vec3 wo() const {
    Vec3 w = fromAngle(GetParam().theta);
    w.z *= GetParam().side;
    return w;
  }
};

TEST_P(RoughDielectric, SamplingFitsThePdf) {
  const RoughDielectricBSDF bo = bsdf();
  const BSDF& b = bo;
  const Vec3 w = wo();
  int dof = 0;
  const double p = samplingPValue(b, w, -1, 32, dof);
  EXPECT_GT(p, 1e-3) << "dof " << dof;
}

TEST_P(RoughDielectric, WeightIsEvalOverPdf) {
  const RoughDielectricBSDF bo = bsdf();
  const BSDF& b = bo;
  const Vec3 w = wo();
  for (size_t i = 0; i < 20000; ++i) {
    BSDFSample s;
    if (!b.sample(w, rnd(i, 0), {rnd(i, 1), rnd(i, 2)}, s)) continue;
    const float pdf = b.pdf(w, s.wi);
    ASSERT_GT(pdf, 0);
    EXPECT_NEAR(pdf, s.pdf, 2e-3f * pdf);
    const float f = b.eval(w, s.wi).x;
    EXPECT_NEAR(f / pdf, s.weight.x, 2e-3f * s.weight.x + 1e-6f);
    EXPECT_LE(s.weight.x * b.adjointScale(w, s.wi), 1 + 1e-5f);
    if (s.wi.z * w.z > 0) {
      const float rev = b.eval(s.wi, w).x / std::abs(w.z);
      EXPECT_NEAR(f / std::abs(s.wi.z), rev, 1e-3f * rev + 1e-6f);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, RoughDielectric,
                         testing::Values(RoughGlassCase{Microfacet::Type::GGX, 0.1f, 30, 1},
                                         RoughGlassCase{Microfacet::Type::GGX, 0.4f, 70, 1},
                                         RoughGlassCase{Microfacet::Type::GGX, 0.2f, 20, -1},
                                         RoughGlassCase{Microfacet::Type::GGX, 0.5f, 50, -1},
                                         RoughGlassCase{Microfacet::Type::Beckmann, 0.1f, 60, 1},
                                         RoughGlassCase{Microfacet::Type::Beckmann, 0.3f, 10, -1},
                                         RoughGlassCase{Microfacet::Type::Beckmann, 0.6f, 45, 1}),
                         [](const testing::TestParamInfo<RoughGlassCase>& i) {
                           return std::string(i.param.type == Microfacet::Type::GGX ? "ggx"
                                                                                    : "beckmann") +
                                  "_a" + std::to_string(int(i.param.alpha * 100)) + "_theta" +
                                  std::to_string(int(i.param.theta)) +
                                  (i.param.side > 0 ? "_out" : "_in");
                         });

// As alpha goes to 0 it becomes the smooth dielectric: reflection with
// probability F(theta) (binomial z-test at 1e-3 over 6 cases, Sidak) and
// refraction along Snell's direction (Beckmann, whose normals' tail is
// Gaussian: at alpha 1e-4 none strays 2e-3 from the macro-normal).
TEST(RoughDielectricLimit, NearlySmoothIsTheSmoothDielectric) {
  RoughDielectricBSDF bo(Microfacet(Microfacet::Type::Beckmann, 1e-4f), 1.5f, Color(1), Color(1));
  const BSDF& b = bo;
  const double zc = normalCritical(sidak(1e-3, 6));
  for (float side : {1.0f, -1.0f})
    for (float theta : {10.0f, 35.0f, 60.0f}) {
      Vec3 wo = fromAngle(theta);
      wo.z *= side;
      const DielectricFresnel f = fresnelDielectric(wo.z, 1.5f);
      const int n = 40000;
      int reflected = 0;
      for (int i = 0; i < n; ++i) {
        BSDFSample s;
        if (!b.sample(wo, rnd(size_t(i), 0), {rnd(size_t(i), 1), rnd(size_t(i), 2)}, s)) continue;
        if (s.wi.z * wo.z > 0) {
          ++reflected;
        } else {
          const float sinI = std::sqrt(1 - wo.z * wo.z), sinT = std::sqrt(1 - s.wi.z * s.wi.z);
          EXPECT_NEAR(sinI, sinT * f.etaIT, 2e-3f);
        }
      }
      if (f.F < 1) {
        const double sd = std::sqrt(f.F * (1 - f.F) / n);
        EXPECT_LT(std::abs(double(reflected) / n - f.F) / sd, zc) << theta << " " << side;
      } else {
        EXPECT_EQ(reflected, n);
      }
    }
}

}  // namespace
}  // namespace kiln::test

namespace kiln::test {
namespace {

// Anisotropic roughness (alpha_u along x, alpha_v along y) on roughconductor
// and roughdielectric: sampling against the pdf (chi-squared at 1e-3 per
// case) from directions off both axes, weight = eval / pdf, reciprocity, a
// white conductor's albedo at most 1 (one-sided z at 1e-3), and the lobe's
// orientation. A 0.05-wide lobe is kept off the pole, where the expected
// counts' quadrature at the dielectric's subdivision is too coarse for it.
struct AnisoCase {
  Microfacet::Type type;
  float alphaU, alphaV, theta, phi;
};

void PrintTo(const AnisoCase& c, std::ostream* os) {
  *os << (c.type == Microfacet::Type::GGX ? "ggx" : "beckmann") << " alpha_u=" << c.alphaU
      << " alpha_v=" << c.alphaV << " theta=" << c.theta << " phi=" << c.phi;
}

Vec3 fromAngles(float theta, float phi) {
  const float t = theta * kPi / 180, p = phi * kPi / 180;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

class AnisotropicRough : public testing::TestWithParam<AnisoCase> {
 protected:
  Microfacet dist() const { return {GetParam().type, GetParam().alphaU, GetParam().alphaV}; }
  Vec3 wo() const { return fromAngles(GetParam().theta, GetParam().phi); }
};

TEST_P(AnisotropicRough, ConductorSamplingFitsThePdf) {
  const RoughConductorBSDF bo(dist(), ConductorTints(kEta, kK, Color(1)));
  int dof = 0;
  EXPECT_GT(samplingPValue(bo, wo(), 0, 48, dof), 1e-3) << "dof " << dof;
}

TEST_P(AnisotropicRough, DielectricSamplingFitsThePdfFromBothSides) {
  const RoughDielectricBSDF bo(dist(), 1.5f, Color(1), Color(1));
  for (float side : {1.0f, -1.0f}) {
    Vec3 w = wo();
    w.z *= side;
    int dof = 0;
    EXPECT_GT(samplingPValue(bo, w, -1, 32, dof), 1e-3) << "side " << side << " dof " << dof;
  }
}

TEST_P(AnisotropicRough, ConductorWeightIsEvalOverPdfReciprocalAndAtMostOne) {
  const RoughConductorBSDF bo(dist(), ConductorTints(Color(0), Color(1), Color(1)));
  const BSDF& b = bo;
  const Vec3 w = wo();
  Welford albedo;
  for (size_t i = 0; i < 20000; ++i) {
    BSDFSample s;
    if (!b.sample(w, 0, {rnd(i, 1), rnd(i, 2)}, s)) {
      albedo.add(0);
      continue;
    }
    const float f = b.eval(w, s.wi).x, pdf = b.pdf(w, s.wi);
    ASSERT_GT(pdf, 0);
    EXPECT_NEAR(pdf, s.pdf, 1e-3f * pdf);
    EXPECT_NEAR(f / pdf, s.weight.x, 2e-3f * s.weight.x + 1e-6f);
    const float fwd = f / s.wi.z, rev = b.eval(s.wi, w).x / w.z;
    EXPECT_NEAR(fwd, rev, 1e-3f * fwd + 1e-6f);
    albedo.add(s.weight.x);
  }
  EXPECT_LE(albedo.mean, 1 + normalCritical(1e-3) * std::sqrt(albedo.varianceOfMean()));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, AnisotropicRough,
    testing::Values(AnisoCase{Microfacet::Type::Beckmann, 0.05f, 0.3f, 40, 30},
                    AnisoCase{Microfacet::Type::Beckmann, 0.4f, 0.1f, 70, 120},
                    AnisoCase{Microfacet::Type::Beckmann, 0.3f, 0.05f, 15, 200},
                    AnisoCase{Microfacet::Type::GGX, 0.05f, 0.3f, 60, 75},
                    AnisoCase{Microfacet::Type::GGX, 0.5f, 0.15f, 20, 300},
                    AnisoCase{Microfacet::Type::GGX, 0.1f, 0.6f, 85, 10}),
    [](const testing::TestParamInfo<AnisoCase>& i) {
      const AnisoCase& c = i.param;
      return std::string(c.type == Microfacet::Type::GGX ? "ggx" : "beckmann") + "_u" +
             std::to_string(int(c.alphaU * 100)) + "_v" + std::to_string(int(c.alphaV * 100)) +
             "_theta" + std::to_string(int(c.theta)) + "_phi" + std::to_string(int(c.phi));
    });

// alpha_u roughens along x: swapping the two alphas is the same lobe mirrored
// about x = y, a small alpha_u keeps reflections tight along x and spreads
// them along y, and equal alphas are the isotropic distribution exactly.
TEST(AnisotropicMicrofacet, AlphaUIsTheRoughnessAlongX) {
  for (auto type : {Microfacet::Type::Beckmann, Microfacet::Type::GGX}) {
    const Microfacet uv(type, 0.05f, 0.4f), vu(type, 0.4f, 0.05f), iso(type, 0.2f),
        isoPair(type, 0.2f, 0.2f);
    for (size_t i = 0; i < 200; ++i) {
      const Vec3 m = squareToUniformHemisphere({rnd(i, 3), rnd(i, 4)});
      const Vec3 v = squareToUniformHemisphere({rnd(i, 5), rnd(i, 6)});
      const Vec3 mSwap(m.y, m.x, m.z), vSwap(v.y, v.x, v.z);
      EXPECT_NEAR(uv.D(m), vu.D(mSwap), 1e-4f * uv.D(m) + 1e-12f);
      EXPECT_NEAR(uv.G1(v, m), vu.G1(vSwap, mSwap), 1e-5f);
      EXPECT_EQ(iso.D(m), isoPair.D(m));
      EXPECT_EQ(iso.G1(v, m), isoPair.G1(v, m));
    }
    // Reflections at normal incidence: mean squared x and y of wi.
    const RoughConductorBSDF bo(uv, ConductorTints(Color(0), Color(1), Color(1)));
    const BSDF& b = bo;
    Welford x2, y2;
    for (size_t i = 0; i < 20000; ++i) {
      BSDFSample s;
      if (!b.sample(Vec3(0, 0, 1), 0, {rnd(i, 1), rnd(i, 2)}, s)) continue;
      x2.add(s.wi.x * s.wi.x);
      y2.add(s.wi.y * s.wi.y);
    }
    EXPECT_LT(x2.mean * 10, y2.mean);
  }
}

}  // namespace
}  // namespace kiln::test
