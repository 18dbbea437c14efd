// Pipeline A stages 1-6 end to end, triangle labelling and face votes.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "skelform/parts/pipeline.h"
#include "test_common.h"

namespace skelform {
namespace {

TEST(FaceLabels, AreaWeightedVote) {
  // Face 0 = a big triangle labelled 2 and two small ones labelled 1: area wins over count.
  const std::vector<double> v = {0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1};
  const std::vector<int32_t> t = {0, 1, 2, 3, 4, 5, 3, 5, 4, 0, 1, 2};
  MeshView m{v.data(), 6, t.data(), 4};
  const std::vector<int32_t> labels = {2, 1, 1, 3};
  const std::vector<int32_t> face = {0, 0, 0, 1};
  const std::vector<int32_t> f = face_labels_from_triangles(m, labels, face, 3);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], 2);
  EXPECT_EQ(f[1], 3);
  EXPECT_EQ(f[2], -1);  // no triangle
  // Equal areas tie to the lowest id.
  const std::vector<int32_t> f2 = face_labels_from_triangles(m, {5, 4, 4, 3}, {1, 0, 0, 1}, 2);
  EXPECT_EQ(f2[1], 3);  // areas 50 (label 5) vs 50 (label 3)
  EXPECT_EQ(f2[0], 4);
  EXPECT_THROW(face_labels_from_triangles(m, labels, {0, 0, 9, 1}, 3), InvalidInputError);
  EXPECT_THROW(face_labels_from_triangles(m, {1}, face, 3), InvalidInputError);
}

// A box x in [2, 17] in a grid nx wide, labelled 1 below x = 8 and 0 from there; three
// triangles: mostly over label 0, over label 1, and one outside at x = far_x.
struct TwoSlabs {
  GridGeometry g;
  VoxelGrid solid;
  std::vector<int32_t> labels;
  std::vector<double> v;
  std::vector<int32_t> t = {0, 1, 2, 3, 4, 5, 6, 7, 8};
  MeshView mesh() const { return MeshView{v.data(), 9, t.data(), 3}; }
};

TwoSlabs two_slabs(int nx, double far_x) {
  TwoSlabs s;
  s.g.dims = {nx, 10, 10};
  s.solid = VoxelGrid(s.g);
  test::fill_box(s.solid, {2, 2, 2}, {17, 7, 7});
  s.labels.assign(s.g.size(), -1);
  for (std::size_t c = 0; c < s.g.size(); ++c)
    if (s.solid.cells[c]) s.labels[c] = s.g.voxel(c)[0] < 8 ? 1 : 0;
  s.v = {6, 2, 2, 17, 2, 2, 17, 7, 2,  // mostly x >= 8
         2, 2, 7, 5, 2, 7, 2, 5, 7,    // x < 8
         far_x, 4, 4, far_x + 1, 4, 4, far_x, 5, 4};
  return s;
}

TEST(LabelTriangles, MajorityOfTheVoxelsATriangleCovers) {
  // Two labelled slabs; a triangle lying mostly over the right slab gets its label; a
  // triangle floating outside the solid (beyond the grid, x = 30) takes the nearest object
  // voxel's label.
  const TwoSlabs s = two_slabs(20, 30);
  const GridGeometry& g = s.g;
  const VoxelGrid& solid = s.solid;
  const MeshView m = s.mesh();
  const std::vector<int32_t> out = label_triangles(m, solid, s.labels);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], 0);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(out[2], 0);
  // No labelled voxel: -1 everywhere.
  const std::vector<int32_t> none = label_triangles(m, solid, std::vector<int32_t>(g.size(), -1));
  EXPECT_EQ(none, std::vector<int32_t>(3, -1));
}

TEST(LabelTriangles, InPlaceGivesTheSameLabelsAndRestoresTheField) {
  // The grid reaches far beyond the solid, so the last triangle (x = 37) lies outside the few
  // cells grown round it at first and the field is grown over the whole grid; afterwards the
  // labels are as they were.
  const TwoSlabs s = two_slabs(40, 37);
  const std::vector<int32_t> copy_out = label_triangles(s.mesh(), s.solid, s.labels);
  std::vector<int32_t> field = s.labels;
  const std::vector<int32_t> in_place_out = label_triangles_in_place(s.mesh(), s.solid, field);
  EXPECT_EQ(copy_out, (std::vector<int32_t>{0, 1, 0}));
  EXPECT_EQ(in_place_out, copy_out);
  EXPECT_EQ(field, s.labels);
}

TEST(LabelTriangles, AnUnlabelledObjectVoxelTakesItsFirstLabelledNeighbours) {
  // An object voxel inside the solid without a label (no SV saw it): its labelled neighbours
  // start the growth too, so a triangle lying in it takes the label of the first of them in
  // linear order, (7, 3, 3) on the label-1 side, and the hole is unlabelled again afterwards.
  TwoSlabs s = two_slabs(20, 30);
  const std::size_t hole = s.g.index(8, 4, 4);
  s.labels[hole] = -1;
  s.v = {7.9, 3.9, 4, 8.1, 3.9, 4, 8, 4.1, 4};
  s.t = {0, 1, 2};
  const MeshView m{s.v.data(), 3, s.t.data(), 1};
  std::vector<int32_t> field = s.labels;
  EXPECT_EQ(label_triangles_in_place(m, s.solid, field), (std::vector<int32_t>{1}));
  EXPECT_EQ(field, s.labels);
}

// Closed capsule-union mesh of a stick quadruped: boxes are enough for a watertight input.
TriangleMesh quadruped_mesh() {
  TriangleMesh m;
  auto add = [&](const TriangleMesh& b) {
    const int32_t off = int32_t(m.vertices.size() / 3);
    m.vertices.insert(m.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (int32_t i : b.triangulation.triangles) m.triangulation.triangles.push_back(i + off);
    for (int32_t f : b.triangulation.triangle_face) m.triangulation.triangle_face.push_back(f + int32_t(m.num_faces));
    m.num_faces += b.num_faces;
  };
  add(test::box_mesh({0, 0, 10}, {40, 10, 20}));   // torso
  for (double x : {2.0, 34.0})
    for (double y : {0.0, 7.0}) add(test::box_mesh({x, y, 0}, {x + 3.5, y + 3, 10.5}));  // legs
  add(test::box_mesh({40, 3, 14}, {50, 7, 18}));   // head
  return m;
}

TEST(Pipeline, StickQuadrupedEndToEnd) {
  const TriangleMesh mesh = quadruped_mesh();
  DecomposeOptions o;
  o.voxelize.resolution = 64;
  std::vector<std::string> stages;
  Progress p;
  p.callback = [&](const std::string& s, double) {
    if (stages.empty() || stages.back() != s) stages.push_back(s);
  };
  const DecomposeResult r = decompose_mesh(mesh.view(), o, p);
  ASSERT_EQ(r.triangle_labels.size(), mesh.view().num_triangles);
  for (int32_t l : r.triangle_labels) {
    EXPECT_GE(l, 0);
    EXPECT_LT(l, r.parts.num_parts);
  }
  EXPECT_GE(r.parts.num_parts, 4);
  EXPECT_LE(r.parts.num_parts, 9);
  // "orient": the decompositions in the orderings of the shape's axes (frame_votes). At 64
  // (below vote_resolution) they ran at the requested resolution, so the winner's own stages
  // are the result's and nothing runs after the vote: progress names validate and orient only.
  const std::vector<std::string> expect = {"validate", "orient", "voxelize", "thin", "graph",
                                           "refine", "radii", "decompose", "label"};
  ASSERT_EQ(r.timings.size(), expect.size());
  for (std::size_t i = 0; i < expect.size(); ++i) {
    EXPECT_EQ(r.timings[i].stage, expect[i]);
    EXPECT_GE(r.timings[i].ms, 0.0);
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"validate", "orient"}));
  // Votes at a coarser resolution: the chosen ordering runs again, reporting its stages.
  stages.clear();
  DecomposeOptions coarse = o;
  coarse.vote_resolution = 32;
  decompose_mesh(mesh.view(), coarse, p);
  for (const std::string& s : expect) EXPECT_NE(std::find(stages.begin(), stages.end(), s), stages.end()) << s;
  // Deterministic.
  const DecomposeResult r2 = decompose_mesh(mesh.view(), o);
  EXPECT_EQ(r.triangle_labels, r2.triangle_labels);
  EXPECT_EQ(r.parts.voxel_labels, r2.parts.voxel_labels);
  // One frame: no vote stage.
  o.frame_votes = 1;
  const DecomposeResult one = decompose_mesh(mesh.view(), o);
  ASSERT_FALSE(one.timings.empty());
  for (const StageTiming& t : one.timings) EXPECT_NE(t.stage, "orient");
  o.frame_votes = 7;
  EXPECT_THROW(decompose_mesh(mesh.view(), o), InvalidInputError);
}

// The mesh's vertices in `frame` (a copy): decomposed with align_to_shape off (the identity
// frame), it gives exactly the grid the pipeline builds in that frame.
TriangleMesh in_frame(const TriangleMesh& mesh, const ShapeFrame& frame) {
  TriangleMesh local = mesh;
  local.vertices = vertices_in_frame(mesh.view(), frame);
  return local;
}

void expect_same_decomposition(const DecomposeResult& a, const DecomposeResult& b) {
  EXPECT_EQ(a.voxels.solid.geometry.dims, b.voxels.solid.geometry.dims);
  EXPECT_EQ(a.voxels.solid.cells, b.voxels.solid.cells);
  EXPECT_EQ(a.skeleton.positions, b.skeleton.positions);
  EXPECT_EQ(a.surface.sv_radius, b.surface.sv_radius);
  EXPECT_EQ(a.parts.num_parts, b.parts.num_parts);
  EXPECT_EQ(a.parts.voxel_labels, b.parts.voxel_labels);
  EXPECT_EQ(a.parts.part_parent, b.parts.part_parent);
  EXPECT_EQ(a.triangle_labels, b.triangle_labels);
}

// decompose_mesh with o's option `name` (`field`) set to each of `values` gives exactly r.
void expect_same_for_values(const TriangleMesh& mesh, const DecomposeOptions& o, const DecomposeResult& r,
                            const std::string& name, int DecomposeOptions::*field, std::initializer_list<int> values) {
  for (int value : values) {
    SCOPED_TRACE(name + " " + std::to_string(value));
    DecomposeOptions v = o;
    v.*field = value;
    expect_same_decomposition(r, decompose_mesh(mesh.view(), v));
  }
}

TEST(FrameVote, KeptWinnerIsTheRunInItsFrame) {
  // Votes at the requested resolution: the winner's result is handed on, not computed again.
  // It must be exactly what one run in the chosen frame gives.
  const TriangleMesh mesh = quadruped_mesh();
  DecomposeOptions o;
  o.voxelize.resolution = 64;
  const auto start = std::chrono::steady_clock::now();
  const DecomposeResult r = decompose_mesh(mesh.view(), o);
  const double call_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  // The stages stay disjoint: "orient" holds what the vote cost beyond the winner's own stages,
  // so they add up to no more than the call (the winner's stages ran inside the vote).
  double stages_ms = 0.0;
  for (const StageTiming& t : r.timings) stages_ms += t.ms;
  EXPECT_LE(stages_ms, call_ms + 1.0);
  ASSERT_GE(r.timings.size(), 3u);
  EXPECT_EQ(r.timings[1].stage, "orient");
  DecomposeOptions world = o;
  world.align_to_shape = false;
  const TriangleMesh local = in_frame(mesh, r.frame);
  expect_same_decomposition(r, decompose_mesh(local.view(), world));
  // Any vote_resolution at or above the resolution is the same vote; so are the thread counts.
  expect_same_for_values(mesh, o, r, "vote_resolution", &DecomposeOptions::vote_resolution, {64, 200, 512});
  expect_same_for_values(mesh, o, r, "vote_threads", &DecomposeOptions::vote_threads, {1, 3, 6});
}

TEST(FrameVote, CoarseVoteThenFinalRunAtTheRequestedResolution) {
  const TriangleMesh mesh = quadruped_mesh();
  DecomposeOptions o;
  o.voxelize.resolution = 72;
  o.vote_resolution = 24;
  const DecomposeResult r = decompose_mesh(mesh.view(), o);
  // The chosen frame is one of the six orderings of the principal frame.
  const ShapeFrame principal = mesh_shape_frame(mesh.view());
  int matches = 0;
  for (int a = 0; a < 3; ++a) {
    const auto& row = r.frame.axes[a];
    for (int b = 0; b < 3; ++b) {
      const auto& p = principal.axes[b];
      const double dot = row[0] * p[0] + row[1] * p[1] + row[2] * p[2];
      if (std::abs(std::abs(dot) - 1.0) < 1e-12) ++matches;
    }
  }
  EXPECT_EQ(matches, 3);
  // The grid and every label come from one run at 72 in that frame.
  const GridGeometry expect = voxel_grid_geometry(in_frame(mesh, r.frame).view(), o.voxelize);
  EXPECT_EQ(r.voxels.solid.geometry.dims, expect.dims);
  EXPECT_EQ(*std::max_element(expect.dims.begin(), expect.dims.end()), 72 + 2 * o.voxelize.border);
  DecomposeOptions world = o;
  world.align_to_shape = false;
  expect_same_decomposition(r, decompose_mesh(in_frame(mesh, r.frame).view(), world));
  EXPECT_EQ(r.timings.size(), 9u);
  EXPECT_EQ(r.timings[1].stage, "orient");
  // The choice does not depend on how many votes run at once.
  DecomposeOptions serial = o;
  serial.vote_threads = 1;
  expect_same_decomposition(r, decompose_mesh(mesh.view(), serial));
}

TEST(FrameVote, BadOptionsAreRejected) {
  const TriangleMesh mesh = quadruped_mesh();
  for (int vr : {0, 15, 513, -80}) {
    DecomposeOptions o;
    o.vote_resolution = vr;
    EXPECT_THROW(decompose_mesh(mesh.view(), o), InvalidInputError) << vr;
  }
  for (int t : {0, 7, -1}) {
    DecomposeOptions o;
    o.vote_threads = t;
    EXPECT_THROW(decompose_mesh(mesh.view(), o), InvalidInputError) << t;
  }
}

TEST(FrameVote, ProgressGrowsAndComesFromTheCallingThread) {
  const TriangleMesh mesh = quadruped_mesh();
  DecomposeOptions o;
  o.voxelize.resolution = 64;
  o.vote_threads = 2;
  const std::thread::id caller = std::this_thread::get_id();
  bool other_thread = false;
  std::vector<double> orient;
  Progress p;
  p.callback = [&](const std::string& s, double f) {
    if (std::this_thread::get_id() != caller) other_thread = true;
    if (s == "orient") orient.push_back(f);
  };
  decompose_mesh(mesh.view(), o, p);
  EXPECT_FALSE(other_thread);
  ASSERT_GE(orient.size(), 3u);
  EXPECT_EQ(orient.front(), 0.0);
  EXPECT_EQ(orient.back(), 1.0);
  for (std::size_t i = 1; i < orient.size(); ++i) EXPECT_GE(orient[i], orient[i - 1]);
}

TEST(FrameVote, CancelDuringTheVoteStopsEveryThread) {
  // Cancelled from the callback once the vote is under way: every vote (also the one on the
  // other thread) unwinds and the call throws CancelledError.
  const TriangleMesh mesh = quadruped_mesh();
  DecomposeOptions o;
  o.voxelize.resolution = 96;
  CancelToken token;
  Progress p;
  p.cancel = &token;
  int calls = 0;
  p.callback = [&](const std::string& s, double f) {
    if (s == "orient" && f > 0.0 && ++calls == 2) token.cancel();
  };
  EXPECT_THROW(decompose_mesh(mesh.view(), o, p), CancelledError);
  // A failure in a vote (here the memory limit, the same in every ordering) comes back as itself.
  o.voxelize.memory_limit_bytes = 1 << 20;
  EXPECT_THROW(decompose_mesh(mesh.view(), o), ResourceLimitError);
}

TEST(FrameVote, CancelDuringTheVoteReturnsPromptly) {
  // Halfway through the vote the caller cancels, by its token or by a callback that throws (what
  // the Python binding does when the callback raised): the call throws CancelledError before
  // the rest of the call could have run, and no progress is reported after the cancel.
  // Two votes on two threads: the other thread's vote is halfway too and must stop as well.
  const TriangleMesh mesh = quadruped_mesh();
  DecomposeOptions o;
  o.voxelize.resolution = 96;
  o.frame_votes = 2;
  o.vote_threads = 2;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  decompose_mesh(mesh.view(), o);
  const double full_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  for (const bool by_token : {true, false}) {
    SCOPED_TRACE(by_token ? "token" : "callback throws");
    CancelToken token;
    Progress p;
    p.cancel = &token;
    Clock::time_point cancelled;
    bool after_cancel = false;
    p.callback = [&](const std::string& s, double f) {
      if (token.is_cancelled() || cancelled != Clock::time_point{}) after_cancel = true;
      if (s != "orient" || f < 0.5) return;
      cancelled = Clock::now();
      if (!by_token) throw CancelledError();
      token.cancel();
    };
    EXPECT_THROW(decompose_mesh(mesh.view(), o, p), CancelledError);
    ASSERT_NE(cancelled, Clock::time_point{});
    const double stop_ms = std::chrono::duration<double, std::milli>(Clock::now() - cancelled).count();
    // The bound is a whole call, not a fraction of one: a load-tolerant check (timings are not
    // asserted tightly in tests) that still fails when the cancel waits for the final run.
    EXPECT_LT(stop_ms, full_ms) << "a whole call takes " << full_ms << " ms";
    EXPECT_FALSE(after_cancel);
  }
}

TEST(Pipeline, CancelStopsIt) {
  const TriangleMesh mesh = quadruped_mesh();
  CancelToken token;
  token.cancel();
  Progress p;
  p.cancel = &token;
  EXPECT_THROW(decompose_mesh(mesh.view(), {}, p), CancelledError);
}

TEST(Pipeline, MemoryLimitCoversTheWholePipeline) {
  // A limit the voxelizer alone would accept (a few bytes a cell) but the pipeline's grids
  // would not: refused before any grid is allocated, naming the pipeline.
  const TriangleMesh mesh = quadruped_mesh();
  DecomposeOptions o;
  o.voxelize.resolution = 64;
  const std::size_t cells = voxel_grid_geometry(mesh.view(), o.voxelize).size();
  o.voxelize.memory_limit_bytes = cells * 8;
  try {
    decompose_mesh(mesh.view(), o);
    FAIL() << "expected ResourceLimitError";
  } catch (const ResourceLimitError& e) {
    EXPECT_NE(std::string(e.what()).find("decomposing at resolution 64"), std::string::npos) << e.what();
  }
  // Room for one pipeline but not two: the votes run one at a time, with the same result.
  o.voxelize.memory_limit_bytes = cells * 32;
  DecomposeResult limited;
  EXPECT_NO_THROW(limited = decompose_mesh(mesh.view(), o));
  DecomposeOptions roomy;
  roomy.voxelize.resolution = 64;
  EXPECT_EQ(limited.triangle_labels, decompose_mesh(mesh.view(), roomy).triangle_labels);
}

TEST(Pipeline, InvalidMeshIsRejected) {
  MeshView empty;
  EXPECT_THROW(decompose_mesh(empty), InvalidInputError);
}

void check_psb_model(const std::string& rel, int min_parts, int max_parts) {
  const std::string path = test::shared_data(rel);
  SKIP_IF_NO_SHARED_DATA(path);
  const TriangleMesh mesh = test::load_test_mesh(path);
  const DecomposeResult r = decompose_mesh(mesh.view());
  EXPECT_GE(r.parts.num_parts, min_parts) << rel;
  EXPECT_LE(r.parts.num_parts, max_parts) << rel;
  ASSERT_EQ(r.triangle_labels.size(), mesh.view().num_triangles);
  for (int32_t l : r.triangle_labels) ASSERT_GE(l, 0) << rel << ": every triangle gets a part";
  const std::vector<int32_t> faces =
      face_labels_from_triangles(mesh.view(), r.triangle_labels, mesh.triangulation.triangle_face, int(mesh.num_faces));
  for (int32_t l : faces) ASSERT_GE(l, 0);
  std::set<int32_t> used(r.triangle_labels.begin(), r.triangle_labels.end());
  EXPECT_GE(int(used.size()), min_parts) << rel << ": parts must reach the surface";
}

TEST(Pipeline, PsbFourLeg) { check_psb_model("psb/FourLeg/381.off", 5, 14); }
TEST(Pipeline, PsbHuman) { check_psb_model("psb/Human/1.off", 5, 18); }

}  // namespace
}  // namespace skelform

namespace skelform {
namespace {

// The voxel stages of the pipeline on a synthetic solid (no mesh): thinning, graph,
// refinement, radii, decomposition with the resolution-80 defaults.
PartDecomposition decompose_solid(const VoxelGrid& solid) {
  const DecomposeOptions o;
  const ThinningResult thin = thin_curve_skeleton(solid, o.thinning);
  const SkeletonGraph graph = build_skeleton_graph(thin.skeleton_voxels, solid.geometry, o.graph);
  const SkeletonGraph refined = refine_skeleton(graph, solid, o.refine, o.graph);
  SurfaceRadiiOptions ro = o.radii;
  ro.assign_all_object_voxels = true;
  const SurfaceAssignment sa = assign_surface_voxels(solid, refined.positions, ro);
  return decompose_parts(solid, refined, sa, o.decomposition);
}

int label_at(const VoxelGrid& solid, const PartDecomposition& p, test::Point x) {
  const Voxel v{int(std::lround(x[0])), int(std::lround(x[1])), int(std::lround(x[2]))};
  return p.voxel_labels[solid.geometry.index(v)];
}

TEST(PipelineVoxelStages, QuadrupedSolidHasTorsoFourLegsHeadTail) {
  const test::QuadrupedLayout q;
  const VoxelGrid solid = test::quadruped_solid(q);
  const PartDecomposition p = decompose_solid(solid);
  EXPECT_EQ(p.num_parts, 7);
  const int torso = label_at(solid, p, {40, 20, 30});
  EXPECT_EQ(torso, p.base_part);
  std::set<int> labels{torso};
  for (int l = 0; l < 4; ++l) labels.insert(label_at(solid, p, {q.leg_top[l][0], q.leg_top[l][1], 14}));
  labels.insert(label_at(solid, p, q.head_c));
  labels.insert(label_at(solid, p, {8, 20, 36}));
  EXPECT_EQ(labels.size(), 7u) << "torso, 4 legs, head, tail";
  EXPECT_EQ(label_at(solid, p, {26, 20, 30}), torso);  // not split at the leg joints
  EXPECT_EQ(label_at(solid, p, {54, 20, 30}), torso);
}

TEST(PipelineVoxelStages, StarSolidBaseIsTheCentre) {
  const VoxelGrid solid = test::star_solid();
  const PartDecomposition p = decompose_solid(solid);
  EXPECT_EQ(label_at(solid, p, {32, 32, 12}), p.base_part);
  std::set<int> arms;
  for (int a = 0; a < 5; ++a) {
    const double t = 2.0 * M_PI * a / 5.0;
    const int l = label_at(solid, p, {32 + 21 * std::cos(t), 32 + 21 * std::sin(t), 12});
    EXPECT_NE(l, p.base_part);
    arms.insert(l);
  }
  EXPECT_EQ(arms.size(), 5u);
}

}  // namespace
}  // namespace skelform
