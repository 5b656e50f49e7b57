#include "render/bsdfs/fresnel.h"

namespace kiln {

DielectricFresnel fresnelDielectric(float cosThetaI, float eta) {
  DielectricFresnel r;
  const bool outside = cosThetaI >= 0;
  r.etaIT = outside ? eta : 1 / eta;
  r.etaTI = outside ? 1 / eta : eta;
  const float cosI = std::abs(cosThetaI);
  // Snell: sin_t = sin_i / eta_it
  const float sin2T = r.etaTI * r.etaTI * std::max(0.0f, 1 - cosI * cosI);
  if (sin2T >= 1) {  // total internal reflection
    r.F = 1;
    r.cosThetaT = 0;
    return r;
  }
  const float cosT = std::sqrt(1 - sin2T);
  const float rs = (cosI - r.etaIT * cosT) / (cosI + r.etaIT * cosT);
  const float rp = (r.etaIT * cosI - cosT) / (r.etaIT * cosI + cosT);
  r.F = 0.5f * (rs * rs + rp * rp);
  r.cosThetaT = outside ? -cosT : cosT;
  return r;
}

Color fresnelConductor(float cosThetaI, const Color& eta, const Color& k) {
  const float c2 = cosThetaI * cosThetaI, s2 = 1 - c2, s4 = s2 * s2;
  Color out;
  for (int i = 0; i < 3; ++i) {
    const float e2 = eta[i] * eta[i], k2 = k[i] * k[i];
    const float t0 = e2 - k2 - s2;
    const float a2b2 = std::sqrt(std::max(0.0f, t0 * t0 + 4 * e2 * k2));
    const float a = std::sqrt(std::max(0.0f, 0.5f * (a2b2 + t0)));
    const float t1 = a2b2 + c2, t2 = 2 * cosThetaI * a;
    const float rs = (t1 - t2) / (t1 + t2);
    const float t3 = c2 * a2b2 + s4, t4 = t2 * s2;
    const float rp = rs * (t3 - t4) / (t3 + t4);
    out[i] = 0.5f * (rp + rs);
  }
  return out;
}

}  // namespace kiln
