#include <sdfcloth/sim/metrics.h>

#include <sdfcloth/sim/collider.h>
#include <sdfcloth/util/atomic_file.h>
#include <sdfcloth/util/errors.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sdfcloth {

FrameMetrics measureFrame(const ClothModel& model, const ClothState& state, Vec3f gravity)
{
    const std::size_t n = model.vertexCount();
    if (state.x.size() != n || state.v.size() != n || model.mass.size() != n) {
        throw ValueError("measureFrame: state has " + std::to_string(state.x.size()) + " positions and " +
                         std::to_string(state.v.size()) + " velocities, the model " + std::to_string(n) +
                         " vertices (" + std::to_string(model.mass.size()) + " masses)");
    }
    FrameMetrics m;
    m.time = state.time;
    const double gx = gravity.x, gy = gravity.y, gz = gravity.z;
    double maxSpeedSq = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3f& x = state.x[i];
        const Vec3f& v = state.v[i];
        if (!isFinite(x) || !isFinite(v)) {
            if (m.nonFinite++ == 0) m.firstBadVertex = std::uint32_t(i);
            continue;
        }
        const double mass = model.mass[i];
        const double vv = double(v.x) * v.x + double(v.y) * v.y + double(v.z) * v.z;
        m.kineticEnergy += 0.5 * mass * vv;
        m.potentialEnergy -= mass * (gx * x.x + gy * x.y + gz * x.z);
        if (vv > maxSpeedSq) maxSpeedSq = vv;
    }
    m.maxSpeed = float(std::sqrt(maxSpeedSq));
    return m;
}

void addContactMetrics(FrameMetrics& m, const std::vector<const ColliderEffect*>& colliders)
{
    m.contacts = m.vertexContacts = m.edgeContacts = m.faceContacts = m.culled = m.contactOverflow = 0;
    m.maxPenetration = m.meanPenetration = 0.f;
    double penetrationSum = 0.0; // sum over colliders of mean * contacts, in collider order
    for (const ColliderEffect* c : colliders) {
        if (!c) continue;
        const ColliderStats s = c->stats();
        const std::size_t n = s.detect.contacts();
        m.contacts += n;
        m.vertexContacts += s.detect.vertexContacts;
        m.edgeContacts += s.detect.edgeContacts;
        m.faceContacts += s.detect.faceContacts;
        m.culled += s.detect.edgesCulled + s.detect.facesCulled;
        m.contactOverflow += s.overflowTotal;
        m.maxPenetration = std::max(m.maxPenetration, s.maxPenetration);
        penetrationSum += double(s.meanPenetration) * double(n);
    }
    if (m.contacts > 0) m.meanPenetration = float(penetrationSum / double(m.contacts));
}

MetricsCsvWriter::MetricsCsvWriter(std::string path, int checkpointEvery)
    : mPath(std::move(path)), mEvery(checkpointEvery), mText(std::string(header()) + "\n")
{
}

const char* MetricsCsvWriter::header()
{
    return "frame,time_s,step_seconds,kinetic_energy_j,potential_energy_j,max_speed_m_per_s,non_finite,"
           "first_bad_vertex,contacts,vertex_contacts,edge_contacts,face_contacts,culled,max_penetration_m,"
           "mean_penetration_m,contact_overflow";
}

void MetricsCsvWriter::add(const FrameMetrics& m)
{
    char row[640];
    char bad[16] = "";
    if (m.firstBadVertex != kNoBadVertex) std::snprintf(bad, sizeof bad, "%u", unsigned(m.firstBadVertex));
    std::snprintf(row, sizeof row, "%d,%.10g,%.6g,%.12g,%.12g,%.9g,%zu,%s,%zu,%zu,%zu,%zu,%zu,%.9g,%.9g,%zu\n", m.frame,
                  m.time, m.stepSeconds, m.kineticEnergy, m.potentialEnergy, double(m.maxSpeed), m.nonFinite, bad,
                  m.contacts, m.vertexContacts, m.edgeContacts, m.faceContacts, m.culled, double(m.maxPenetration),
                  double(m.meanPenetration), m.contactOverflow);
    mText += row;
    ++mRows;
    if (mEvery > 0 && ++mSinceFlush >= std::size_t(mEvery)) flush();
}

void MetricsCsvWriter::restore(std::string text, std::size_t rows)
{
    const std::string head = std::string(header()) + "\n";
    if (text.compare(0, head.size(), head) != 0) throw ValueError(mPath + ": restored text does not start with the header");
    mText = std::move(text);
    mRows = rows;
    mSinceFlush = 0;
}

void MetricsCsvWriter::flush()
{
    writeFileAtomically(mPath, mText);
    mSinceFlush = 0;
}

} // namespace sdfcloth
