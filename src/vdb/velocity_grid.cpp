// The flow sampled into an OpenVDB vec3s grid (anemone/velocity_grid.hpp).
#include <anemone/velocity_grid.hpp>

#include <fmt/format.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <mutex>
#include <sstream>
#include <vector>

namespace anemone {

std::array<std::uint64_t, 3> VelocityGridBox::counts() const {
    std::array<std::uint64_t, 3> n{};
    for (int a = 0; a < 3; ++a) {
        const double cells = std::ceil((high[a] - low[a]) / voxel);
        // 2^31 is beyond any grid kMaxGridVoxels allows; a bad box gives 0.
        n[std::size_t(a)] =
            std::isfinite(cells) && cells >= 1.0 && cells < 2147483648.0 ? std::uint64_t(cells) : 0;
    }
    return n;
}

std::uint64_t VelocityGridBox::voxelCount() const {
    const auto n = counts();
    // Each count is below 2^31, so the product of two fits; stop before the third overflows.
    const std::uint64_t xy = n[0] * n[1];
    return n[2] != 0 && xy > UINT64_MAX / n[2] ? UINT64_MAX : xy * n[2];
}

Vec3 VelocityGridBox::centre(std::uint64_t i, std::uint64_t j, std::uint64_t k) const {
    return low + voxel * Vec3(double(i) + 0.5, double(j) + 0.5, double(k) + 0.5);
}

std::string velocityGridProblem(const VelocityGridBox& box) {
    if (!(std::isfinite(box.voxel) && box.voxel > 0.0)) {
        return fmt::format("the voxel size {} is not a positive number of metres", box.voxel);
    }
    for (int a = 0; a < 3; ++a) {
        if (!(std::isfinite(box.low[a]) && std::isfinite(box.high[a]) &&
              box.low[a] < box.high[a])) {
            return fmt::format(
                "the box's {} range {}..{} is empty or not finite: give X0,Y0,Z0:"
                "X1,Y1,Z1 with each low corner below its high one",
                "xyz"[a], box.low[a], box.high[a]);
        }
    }
    const auto n = box.counts();
    const std::uint64_t voxels = box.voxelCount();
    if (n[0] == 0 || n[1] == 0 || n[2] == 0 || voxels > kMaxGridVoxels) {
        return fmt::format(
            "the box at a voxel of {} m is {} x {} x {} voxels, more than the {} a "
            "grid may hold: use a larger voxel or a smaller box",
            box.voxel, n[0], n[1], n[2], kMaxGridVoxels);
    }
    return {};
}

namespace {

// V at every voxel centre, x fastest, computed in parallel over z slices from one snapshot.
std::vector<openvdb::Vec3s> sampleBox(const FlowField& field, double time,
                                      const VelocityGridBox& box) {
    const auto n = box.counts();
    std::vector<openvdb::Vec3s> values(box.voxelCount());
    const FieldSnapshot snapshot = field.snapshot(time);
    tbb::parallel_for(std::uint64_t(0), n[2], [&](std::uint64_t k) {
        for (std::uint64_t j = 0; j < n[1]; ++j) {
            for (std::uint64_t i = 0; i < n[0]; ++i) {
                const Vec3 v = sampleVelocity(snapshot, box.centre(i, j, k));
                values[(k * n[1] + j) * n[0] + i] =
                    openvdb::Vec3s(float(v.x), float(v.y), float(v.z));
            }
        }
    });
    return values;
}

openvdb::Vec3SGrid::Ptr velocityGrid(const std::vector<openvdb::Vec3s>& values,
                                     const VelocityGridBox& box, double time) {
    auto grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    grid->setName("velocity");
    grid->setCreator("anemone");
    grid->setGridClass(openvdb::GRID_UNKNOWN);
    // A velocity: its components are along the world axes whatever the transform.
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    openvdb::math::Transform::Ptr transform =
        openvdb::math::Transform::createLinearTransform(box.voxel);
    const Vec3 origin = box.centre(0, 0, 0);
    transform->postTranslate(openvdb::Vec3d(origin.x, origin.y, origin.z));
    grid->setTransform(transform);
    grid->insertMeta("time", openvdb::DoubleMetadata(time));
    const auto n = box.counts();
    auto voxels = grid->getAccessor();
    for (std::uint64_t k = 0; k < n[2]; ++k) {
        for (std::uint64_t j = 0; j < n[1]; ++j) {
            for (std::uint64_t i = 0; i < n[0]; ++i) {
                voxels.setValueOn(openvdb::Coord(int(i), int(j), int(k)),
                                  values[(k * n[1] + j) * n[0] + i]);
            }
        }
    }
    return grid;
}

}  // namespace

bool writeVelocityGrid(const FlowField& field, double time, const VelocityGridBox& box,
                       const std::filesystem::path& path, std::uint64_t& bytes, std::string& error,
                       OutputFile::Staging staging) {
    if (std::string problem = velocityGridProblem(box); !problem.empty()) {
        error = std::move(problem);
        return false;
    }
    static std::once_flag initialised;
    std::call_once(initialised, [] { openvdb::initialize(); });
    const openvdb::Vec3SGrid::Ptr grid = velocityGrid(sampleBox(field, time, box), box, time);
    std::ostringstream encoded(std::ios::binary);
    try {
        openvdb::io::Stream(encoded).write(openvdb::GridCPtrVec{grid});
    } catch (const openvdb::Exception& e) {
        error = fmt::format("OpenVDB could not encode the grid: {}", e.what());
        return false;
    }
    const std::string data = std::move(encoded).str();
    OutputFile file(path, staging);
    file.write(data.data(), data.size());
    bytes = data.size();
    return file.commit(error);
}

}  // namespace anemone
