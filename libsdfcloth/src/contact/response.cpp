#include <sdfcloth/contact/response.h>

namespace sdfcloth {

const char* toString(ContactResponse r)
{
    switch (r) {
    case ContactResponse::Pbd: return "pbd";
    case ContactResponse::Velocity: return "velocity";
    case ContactResponse::Split: return "split";
    }
    return "?";
}

bool contactScales(const float* w, const float* invMass, int count, float* s)
{
    float denom = 0.f;
    for (int i = 0; i < count; ++i) denom += w[i] * w[i] * invMass[i];
    if (!(denom > 0.f)) {
        for (int i = 0; i < count; ++i) s[i] = 0.f;
        return false;
    }
    for (int i = 0; i < count; ++i) s[i] = w[i] * invMass[i] / denom;
    return true;
}

Vec3f frictionChange(const Vec3f& vtRel, float dvNormal, const Friction& f)
{
    const float speed = length(vtRel);
    if (!(speed > 0.f)) return {};
    if (speed <= f.staticCoefficient * dvNormal) return -vtRel; // sticks
    const float cut = f.dynamicCoefficient * dvNormal;
    return vtRel * -(cut < speed ? cut / speed : 1.f);
}

Vec3f splitPointChange(const Vec3f& v, const Vec3f& n, float C, float h, const Vec3f& vSurface,
                       const Friction& friction, bool* applied, Vec3f* landing, bool projected,
                       Vec3f* frictionPart)
{
    if (frictionPart) *frictionPart = Vec3f{};
    const Vec3f rel = v - vSurface;
    const float vn = dot(rel, n);
    const float target = -C / h; // normal speed (relative) that ends the substep on the shell
    const float lift = target > 0.f ? target : 0.f;
    if (landing) *landing = n * lift;
    if (!(vn < target) && !(projected && vn != target)) {
        if (applied) *applied = false;
        if (landing) *landing = Vec3f{};
        return {};
    }
    if (applied) *applied = true;
    const float dvn = target - vn; // > 0 unless projected
    const Vec3f vt = rel - n * vn;
    // The normal impulse that friction scales with: stopping the approach, not the lift.
    const float real = dvn - lift > 0.f ? dvn - lift : 0.f;
    const Vec3f slip = frictionChange(vt, real, friction);
    if (frictionPart) *frictionPart = slip;
    return n * dvn + slip;
}

} // namespace sdfcloth
