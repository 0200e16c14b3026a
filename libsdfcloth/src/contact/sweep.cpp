#include <sdfcloth/contact/sweep.h>

namespace sdfcloth {
namespace {

template <typename Q>
bool sweepPoint(Q& sdf, const Vec3f& a, const Vec3f& motion, float len, float thickness, float bound, float* t,
                Vec3f* grad)
{
    float phi = sdf.wsValue(a);
    if (!(phi >= thickness)) return false; // started in contact: the discrete contacts hold it
    *t = 0.f;
    const float tolerance = kSweepTolerance * thickness;
    for (int k = 0; k < kSweepSteps; ++k) {
        float gap = phi - thickness;
        if (gap <= tolerance) {
            sdf.wsValueAndGradient(a + motion * *t, grad);
            if (dot(motion, *grad) < 0.f) return true;
            // Leaving the shell: step on by the tolerance, which can take it at most the
            // tolerance into the shell before the next look.
            gap = tolerance;
        }
        *t += gap / (bound * len);
        if (*t >= 1.f) return false;
        phi = sdf.wsValue(a + motion * *t);
    }
    return false;
}

} // namespace

bool sweepPointToShell(const Sdf& sdf, const Vec3f& a, const Vec3f& motion, float len, float thickness,
                       float gradientBound, float* t, Vec3f* grad)
{
    return sweepPoint(sdf, a, motion, len, thickness, gradientBound, t, grad);
}

bool sweepPointToShell(SdfReader& sdf, const Vec3f& a, const Vec3f& motion, float len, float thickness,
                       float gradientBound, float* t, Vec3f* grad)
{
    return sweepPoint(sdf, a, motion, len, thickness, gradientBound, t, grad);
}

} // namespace sdfcloth
