#include <sdfcloth/util/errors.h>

#include <cmath>
#include <sstream>

namespace sdfcloth {

std::string settingValue(double v)
{
    std::ostringstream s;
    s.precision(7);
    s << v;
    return s.str();
}

SettingCheck checkNonNegative(const char* key, float v)
{
    if (v >= 0.f && std::isfinite(v)) return std::nullopt;
    return SettingIssue{key, "must be >= 0, got " + settingValue(v)};
}

SettingCheck checkPositive(const char* key, float v, bool allowInfinity)
{
    if (v > 0.f && (allowInfinity || std::isfinite(v))) return std::nullopt;
    return SettingIssue{key, "must be > 0, got " + settingValue(v)};
}

SettingCheck checkHalfOpen(const char* key, float v, float lo, float hi, const char* range)
{
    if (v >= lo && v < hi) return std::nullopt;
    return SettingIssue{key, std::string("must be in ") + range + ", got " + settingValue(v)};
}

SettingCheck firstIssue(std::initializer_list<SettingCheck> checks, const std::string& prefix)
{
    for (const SettingCheck& c : checks)
        if (c) return SettingIssue{prefix + c->key, c->problem};
    return std::nullopt;
}

} // namespace sdfcloth
