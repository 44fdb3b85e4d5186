// The multibody server in process (no DDS): checkpoint/restore continues bit for bit (full and
// modified Newton), a checkpoint restored twice, bad blobs refused by byte and field; and the
// case's distributed loads (Multibody.distributed_loads) reaching the model, with their errors.
#include "adapters/structure/multibody_model.hpp"
#include "adapters/structure/multibody_server.hpp"
#include "solvers/state/state_blob.hpp"
#include "solvers/structure/static_solver.hpp"
#include "tests/structure/multibody_test_support.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace swashplate::testing {
namespace {

// A pitch bearing driven by an actuator, a three-node blade with a follower distributed load, an
// offset tip mass, gravity and substeps: every kind of carried state (ramps, multipliers, unwrapped
// joint angle, pseudo-accelerations).
std::string checkpointCase(bool modified, bool predictor = false, bool corotate_nodes = false) {
  return fmt::format(R"(
name: "checkpoint"
time {{ start: 0 end: 1 dt: 0.01 }}
participants {{ name: "blade" role: STRUCTURE model: "multibody" multibody {{
  nodes {{ name: "p0" }}
  nodes {{ name: "p1" position {{ x: 0.5 }} }}
  nodes {{ name: "p2" position {{ x: 1 }} }}
  nodes {{ name: "p3" position {{ x: 1.5 }} }}
  nodes {{ name: "p4" position {{ x: 2 }} }}
  sections {{ name: "s" ea: 1e7 ga2: 1e6 ga3: 1e6 gj: 1e3 ei2: 2e3 ei3: 1e4 mass_per_length: 5 i22: 0.001 i33: 0.01 }}
  beams {{ name: "e0" nodes: ["p0", "p1", "p2"] section: "s" }}
  beams {{ name: "e1" nodes: ["p2", "p3", "p4"] section: "s" }}
  bodies {{ name: "tip" node: "p4" mass: 2 cg_offset {{ y: 0.05 }} inertia_diagonal {{ x: 0.01 y: 0.01 z: 0.01 }} }}
  joints {{ name: "bearing" type: REVOLUTE node_b: "p0" axis {{ x: 1 }} driver {{ actuator: "ctl.pitch" scale: 0.5 }} }}
  distributed_loads {{ beams: ["e0", "e1"] force_start {{ z: 40 }} force_end {{ z: 10 }} moment_start {{ x: 2 }} follower: true }}
  gravity {{ z: -9.81 }}
  solver {{ substeps: 2 modified_newton: {} extrapolated_predictor: {} corotate_nodes: {} }}
  sensors {{ name: "tip_z" kind: NODE_POSITION target: "p4" component: 2 }}
  sensors {{ name: "tip_y" kind: NODE_VELOCITY target: "p4" component: 1 }}
  sensors {{ name: "tip_pitch" kind: NODE_ROTATION target: "p4" component: 0 }}
  sensors {{ name: "bearing_moment" kind: JOINT_MOMENT target: "bearing" component: 0 }}
  sensors {{ name: "root_shear" kind: BEAM_FORCE target: "e0" component: 2 }}
}} }}
)",
                     modified ? "true" : "false", predictor ? "true" : "false", corotate_nodes ? "true" : "false");
}

struct SteppedServer {
  std::unique_ptr<runtime::Server> server;
  explicit SteppedServer(const cases::LoadedCase& loaded) : server(adapters::makeMultibody(loaded.value, loaded.value.participants(0))) {
    server->connect({}, {{"ctl", {{"pitch", "rad", ""}}}});
    runtime::StepOutputs out;
    server->initialize({}, out);
  }
  // Steps [from, to): all sensors of all steps.
  std::vector<double> advance(int from, int to) {
    std::vector<double> all;
    for (int n = from; n < to; ++n) {
      runtime::StepInputs in;
      in.signals["ctl"] = {0.3 * std::sin(0.4 * n)};
      runtime::StepContext ctx;
      ctx.tag.step = n;
      ctx.time = n * 0.01;
      ctx.dt = 0.01;
      runtime::StepOutputs out;
      server->advance(ctx, in, out);
      all.insert(all.end(), out.sensors.begin(), out.sensors.end());
    }
    return all;
  }
};

// Bit-for-bit equality (NaN-safe, -0 vs 0 distinguished).
bool identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::filesystem::path scratchDirectory(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("swashplate-{}-{}", name, getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void continuesBitForBit(bool modified, bool predictor = false, bool corotate_nodes = false) {
  const cases::LoadedCase loaded = load(checkpointCase(modified, predictor, corotate_nodes));
  for (const auto& d : cases::validateCase(loaded, adapters::modelInfo))
    EXPECT_FALSE(contains(d.field, "multibody")) << d.format();
  const auto dir = scratchDirectory(corotate_nodes ? "mbckpt-nodes" : predictor ? "mbckpt-predictor" : modified ? "mbckpt-modified" : "mbckpt-full");
  SteppedServer original(loaded);
  original.advance(0, 12);
  original.server->checkpoint(dir);
  const std::vector<double> reference = original.advance(12, 30);
  ASSERT_FALSE(reference.empty());
  // The blade moves: the comparison is not of constants.
  EXPECT_GT(std::abs(reference[0] - reference[reference.size() - 6]), 1e-4);

  SteppedServer restored(loaded);
  restored.server->restore(dir);
  const std::vector<double> again = restored.advance(12, 30);
  EXPECT_TRUE(identical(reference, again)) << "first restore differs, e.g. tip_z " << reference[0] << " vs " << again[0];
  // Restored twice: the same server, after it ran on, goes back and repeats itself exactly.
  restored.server->restore(dir);
  const std::vector<double> twice = restored.advance(12, 30);
  EXPECT_TRUE(identical(reference, twice)) << "second restore differs";
  // A fresh server that never stepped, restored from the checkpoint of a restored one.
  restored.server->restore(dir);
  restored.server->checkpoint(dir);
  SteppedServer third(loaded);
  third.server->restore(dir);
  EXPECT_TRUE(identical(reference, third.advance(12, 30))) << "checkpoint of a restored server differs";
  std::filesystem::remove_all(dir);
}

TEST(MultibodyCheckpoint, ContinuesBitForBitFullNewton) { continuesBitForBit(false); }
TEST(MultibodyCheckpoint, ContinuesBitForBitModifiedNewton) { continuesBitForBit(true); }
// The extrapolated predictor's history is not saved: checkpoint and restore both restart it.
TEST(MultibodyCheckpoint, ContinuesBitForBitExtrapolatedPredictor) { continuesBitForBit(true, true); }
// The node-by-node co-rotation's factorization rotations go with the discarded factorization.
TEST(MultibodyCheckpoint, ContinuesBitForBitCorotatedNodes) { continuesBitForBit(true, true, true); }

std::string refusal(runtime::Server& server, const std::filesystem::path& dir) {
  try {
    server.restore(dir);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "accepted";
}

TEST(MultibodyCheckpoint, BadBlobsAreRefusedByByteAndField) {
  const cases::LoadedCase loaded = load(checkpointCase(false));
  const auto dir = scratchDirectory("mbckpt-bad");
  SteppedServer run(loaded);
  run.advance(0, 3);
  run.server->checkpoint(dir);
  const auto file = dir / "blade.multibody-state";
  std::vector<char> bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const auto rewrite = [&](const std::vector<char>& b) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  const std::vector<double> reference = [&] {
    SteppedServer fresh(loaded);
    fresh.server->restore(dir);
    return fresh.advance(3, 6);
  }();

  // Another kind of blob (a strip server's).
  {
    state::StateBlobWriter other("strip-aero-server", 1);
    other.f64(1.0);
    rewrite(std::vector<char>(other.bytes().begin(), other.bytes().end()));
    const std::string e = refusal(*run.server, dir);
    EXPECT_TRUE(contains(e, "byte 8, field 'kind': expected state of kind 'multibody-structure-server'")) << e;
  }
  // Another version: the u32 after the kind string.
  {
    std::vector<char> b = bytes;
    const std::size_t at = 8 + 8 + std::string("multibody-structure-server").size();
    b[at] = 7;
    rewrite(b);
    const std::string e = refusal(*run.server, dir);
    EXPECT_TRUE(contains(e, "field 'version': expected format version 1 (found 7)")) << e;
  }
  // Truncated in the middle of the node rotations.
  {
    rewrite(std::vector<char>(bytes.begin(), bytes.begin() + 100));
    const std::string e = refusal(*run.server, dir);
    EXPECT_TRUE(contains(e, "byte 94, field 'node rotation': expected 8 more bytes (the blob ends at 100)")) << e;
    EXPECT_TRUE(contains(e, file.string())) << e;
  }
  // Bytes left over.
  {
    std::vector<char> b = bytes;
    b.push_back(0);
    rewrite(b);
    const std::string e = refusal(*run.server, dir);
    EXPECT_TRUE(contains(e, "field 'end': expected the end of the blob (1 bytes left over)")) << e;
  }
  // A checkpoint of a model with another node count.
  {
    const cases::LoadedCase other =
        load(replaced(replaced(checkpointCase(false), "  nodes { name: \"p4\" position { x: 2 } }\n",
                               "  nodes { name: \"p4\" position { x: 2 } }\n  nodes { name: \"p5\" position { x: 2.5 } }\n"),
                      "  bodies", "  beams { name: \"e2\" nodes: [\"p4\", \"p5\"] section: \"s\" }\n  bodies"));
    SteppedServer bigger(other);
    bigger.server->checkpoint(dir);
    const std::string e = refusal(*run.server, dir);
    EXPECT_TRUE(contains(e, "field 'node count': expected 5 (the model restoring it has that many; found 6)")) << e;
  }
  EXPECT_EQ(refusal(*run.server, dir / "missing"), "participant 'blade' (model multibody): cannot read its checkpoint " +
                                                       (dir / "missing" / "blade.multibody-state").string());
  // The refusals changed nothing: the server continues as the reference.
  EXPECT_TRUE(identical(run.advance(3, 6), reference));
  std::filesystem::remove_all(dir);
}

// --- distributed loads through the case ---

// A cantilever of two 3-node beams under a uniform dead load given once for both beams and a
// triangular follower-free load written per beam: the model carries the loads as written, and its
// static tip deflection is q L^4 / (8 EI) + shear (structure_distributed_uniform checks the
// solver; this checks the case path) within 0.1%.
TEST(MultibodyDistributedLoad, CaseLoadsReachTheModel) {
  const std::string text = R"(
name: "dload"
time { start: 0 end: 1 dt: 0.01 }
participants { name: "beam" role: STRUCTURE model: "multibody" multibody {
  nodes { name: "n0" }
  nodes { name: "n1" position { x: 0.5 } }
  nodes { name: "n2" position { x: 1 } }
  nodes { name: "n3" position { x: 1.5 } }
  nodes { name: "n4" position { x: 2 } }
  sections { name: "s" ea: 1e8 ga2: 1e7 ga3: 1e7 gj: 1e3 ei2: 1e3 ei3: 1e3 mass_per_length: 1 i22: 1e-4 i33: 1e-4 }
  beams { name: "a" nodes: ["n0", "n1", "n2"] section: "s" }
  beams { name: "b" nodes: ["n2", "n3", "n4"] section: "s" }
  joints { name: "root" type: CLAMP node_b: "n0" }
  distributed_loads { beams: ["a", "b"] force_start { z: 0.002 } }
  distributed_loads { beams: ["b"] force_start { y: 1 } force_end { y: 3 } moment_start { x: 0.5 } follower: true }
} }
)";
  const cases::LoadedCase loaded = load(text);
  for (const auto& d : cases::validateCase(loaded, adapters::modelInfo))
    EXPECT_FALSE(contains(d.field, "multibody")) << d.format();
  adapters::MultibodyModel built = adapters::buildMultibody(loaded.value.participants(0).multibody());
  const auto& loads = built.model->distributedLoads();
  ASSERT_EQ(loads.size(), 3u);
  EXPECT_TRUE(loads[0].threeNode);
  EXPECT_EQ(loads[0].beam, 0);
  EXPECT_EQ(loads[1].beam, 1);
  EXPECT_EQ(loads[1].forceEnd, structure::Vec3(0.0, 0.0, 0.002));  // absent end: uniform
  EXPECT_EQ(loads[2].forceEnd, structure::Vec3(0.0, 3.0, 0.0));
  EXPECT_EQ(loads[2].momentEnd, structure::Vec3(0.5, 0.0, 0.0));
  EXPECT_TRUE(loads[2].follower);
  EXPECT_FALSE(loads[0].follower);
  // Only the dead load: tip deflection along z.
  built.model->clearDistributedLoads();
  built.model->addDistributedLoad(loads[0]);
  built.model->addDistributedLoad(loads[1]);
  structure::StaticSolver solver(*built.model);
  ASSERT_TRUE(solver.solve().converged);
  const double exact = 0.002 * 16.0 / (8.0 * 1e3) + 0.002 * 4.0 / (2.0 * 1e7);
  const double tip = built.model->state()[4].position.z();
  EXPECT_NEAR(tip / exact - 1.0, 0.0, 1e-3) << tip << " vs " << exact;
}

TEST(MultibodyDistributedLoad, BadLoadsAreNamed) {
  const std::string base = R"(
name: "dload"
time { start: 0 end: 1 dt: 0.01 }
participants { name: "beam" role: STRUCTURE model: "multibody" multibody {
  nodes { name: "n0" }
  nodes { name: "n1" position { x: 1 } }
  sections { name: "s" ea: 1e8 ga2: 1e7 ga3: 1e7 gj: 1e3 ei2: 1e3 ei3: 1e3 mass_per_length: 1 }
  beams { name: "a" nodes: ["n0", "n1"] section: "s" }
  joints { name: "root" type: CLAMP node_b: "n0" }
  LOAD
} }
)";
  const auto problems = [&](const std::string& load_text) {
    const cases::LoadedCase loaded = load(replaced(base, "LOAD", load_text));
    std::string all;
    for (const auto& d : cases::validateCase(loaded, adapters::modelInfo)) all += d.format() + "\n";
    return all;
  };
  std::string p = problems("distributed_loads { beams: [\"a\", \"wing\"] force_start { z: 1 } }");
  EXPECT_TRUE(contains(p, "multibody.distributed_loads[0].beams[1]")) << p;
  EXPECT_TRUE(contains(p, "expected the name of a beam of this model ('a'), found 'wing'")) << p;
  p = problems("distributed_loads { force_start { z: 1 } }");
  EXPECT_TRUE(contains(p, "multibody.distributed_loads[0].beams': expected at least one beam name, found none")) << p;
  p = problems("distributed_loads { beams: [\"a\"] force_end { y: nan } }");
  EXPECT_TRUE(contains(p, "distributed_loads[0].force_end.y")) << p;
  EXPECT_TRUE(contains(p, "expected a finite number, found nan")) << p;
}

}  // namespace
}  // namespace swashplate::testing
