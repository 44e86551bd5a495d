#include "io/vtu_writer.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt32Array.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <set>
#include <stdexcept>
#include <type_traits>

#include "io/atomic_file.hpp"
#include "io/frame_schema.hpp"

namespace pellet::io {

namespace fs = std::filesystem;

static_assert(std::is_standard_layout_v<Vec3> && sizeof(Vec3) == 3 * sizeof(double),
              "Vec3 must be three packed doubles to be handed to VTK without a copy");

namespace {

// Wraps caller memory in a VTK array without copying (save = 1: VTK never frees it). The
// const_cast is safe: the writer only reads its input.
template <class VtkArray, class T>
vtkSmartPointer<VtkArray> wrap(const std::string& name, const T* data, std::size_t n_tuples,
                               int components) {
  auto a = vtkSmartPointer<VtkArray>::New();
  a->SetName(name.c_str());
  a->SetNumberOfComponents(components);
  using V = typename VtkArray::ValueType;
  static_assert(sizeof(T) == sizeof(V) * 1 || sizeof(T) == 3 * sizeof(V));
  if (n_tuples > 0) {
    a->SetArray(reinterpret_cast<V*>(const_cast<T*>(data)),
                static_cast<vtkIdType>(n_tuples) * components, 1);
  }
  return a;
}

void check_fields(const char* what, std::set<std::string>& names, const std::string& name,
                  const void* data, std::size_t n) {
  if (name.empty()) throw std::invalid_argument(std::string(what) + " with an empty name");
  if (!names.insert(name).second)
    throw std::invalid_argument(std::string(what) + " '" + name + "' given twice");
  if (n > 0 && data == nullptr)
    throw std::invalid_argument(std::string(what) + " '" + name + "' has no data");
}

template <class Field>
void check_all(const char* what, std::set<std::string>& names, const std::vector<Field>& fs,
               std::size_t n) {
  for (const auto& f : fs) check_fields(what, names, f.name, f.data, n);
}

void add_field_data(vtkUnstructuredGrid* grid, const FieldData& field) {
  std::set<std::string> names{frame::kTime};
  for (const auto& [name, v] : field.scalars) check_fields("field data", names, name, &v, 1);
  for (const auto& [name, v] : field.vectors) check_fields("field data", names, name, &v, 1);
  vtkFieldData* fd = grid->GetFieldData();
  auto add = [&](const std::string& name, const double* v, int components) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name.c_str());
    a->SetNumberOfComponents(components);
    a->SetNumberOfTuples(1);
    for (int c = 0; c < components; ++c) a->SetValue(c, v[c]);
    fd->AddArray(a);
  };
  add(frame::kTime, &field.time, 1);
  for (const auto& [name, v] : field.scalars) add(name, &v, 1);
  for (const auto& [name, v] : field.vectors) {
    const double xyz[3] = {v.x, v.y, v.z};
    add(name, xyz, 3);
  }
}

// Cells of one type with a fixed number of points each; `conn` holds n_cells * per_cell ids.
void set_cells(vtkUnstructuredGrid* grid, int cell_type, vtkIdType per_cell, vtkIdTypeArray* conn) {
  const vtkIdType n_cells = conn->GetNumberOfValues() / per_cell;
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(n_cells + 1);
  for (vtkIdType c = 0; c <= n_cells; ++c) offsets->SetValue(c, c * per_cell);
  vtkNew<vtkCellArray> cells;
  cells->SetData(offsets, conn);
  vtkNew<vtkUnsignedCharArray> types;
  types->SetNumberOfValues(n_cells);
  types->FillValue(static_cast<unsigned char>(cell_type));
  grid->SetCells(types, cells);
}

vtkSmartPointer<vtkPoints> float64_points(vtkSmartPointer<vtkDoubleArray> xyz) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetData(xyz);
  return points;
}

void write_grid(const fs::path& path, vtkUnstructuredGrid* grid) {
  write_atomically(path, [&](const fs::path& tmp) {
    vtkNew<vtkXMLUnstructuredGridWriter> w;
    w->SetFileName(tmp.c_str());
    w->SetInputData(grid);
    w->SetDataModeToAppended();
    w->EncodeAppendedDataOff();
    w->SetCompressorTypeToZLib();
    w->SetHeaderTypeToUInt64();
    if (w->Write() != 1 || w->GetErrorCode() != vtkErrorCode::NoError) {
      const char* why = vtkErrorCode::GetStringFromErrorCode(w->GetErrorCode());
      throw std::runtime_error("cannot write '" + path.string() + "': VTK writer failed (" +
                               (why ? why : "unknown error") + ")");
    }
  });
}

}  // namespace

void write_particles_vtu(const fs::path& path, const ParticleArrays& frame) {
  const std::size_t n = frame.n;
  if (n > 0 && frame.positions == nullptr)
    throw std::invalid_argument("particle frame without positions");
  std::set<std::string> names;
  check_all("point array", names, frame.scalars, n);
  check_all("point array", names, frame.vectors, n);
  check_all("point array", names, frame.int32s, n);
  check_all("point array", names, frame.int64s, n);

  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(float64_points(wrap<vtkDoubleArray>("Points", frame.positions, n, 3)));

  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i) conn->SetValue(static_cast<vtkIdType>(i), i);
  set_cells(grid, VTK_VERTEX, 1, conn);

  vtkPointData* pd = grid->GetPointData();
  for (const auto& f : frame.scalars) pd->AddArray(wrap<vtkDoubleArray>(f.name, f.data, n, 1));
  for (const auto& f : frame.vectors) pd->AddArray(wrap<vtkDoubleArray>(f.name, f.data, n, 3));
  for (const auto& f : frame.int32s) pd->AddArray(wrap<vtkTypeInt32Array>(f.name, f.data, n, 1));
  for (const auto& f : frame.int64s) pd->AddArray(wrap<vtkTypeInt64Array>(f.name, f.data, n, 1));
  add_field_data(grid, frame.field);
  write_grid(path, grid);
}

void write_mesh_vtu(const fs::path& path, Span<Vec3> vertices, Span<TriangleIndices> triangles,
                    const Mat3& body_to_world, const Vec3& origin, const FieldData& field) {
  if ((vertices.size > 0 && !vertices.data) || (triangles.size > 0 && !triangles.data))
    throw std::invalid_argument("mesh without data");
  for (const auto& t : triangles)
    for (uint32_t v : t)
      if (v >= vertices.size)
        throw std::invalid_argument("mesh triangle refers to vertex " + std::to_string(v) + " of " +
                                    std::to_string(vertices.size));

  vtkNew<vtkUnstructuredGrid> grid;
  auto xyz = vtkSmartPointer<vtkDoubleArray>::New();
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(static_cast<vtkIdType>(vertices.size));
  for (std::size_t i = 0; i < vertices.size; ++i) {
    const Vec3 w = origin + body_to_world * vertices[i];
    const double p[3] = {w.x, w.y, w.z};
    xyz->SetTypedTuple(static_cast<vtkIdType>(i), p);
  }
  grid->SetPoints(float64_points(xyz));

  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(static_cast<vtkIdType>(3 * triangles.size));
  vtkIdType k = 0;
  for (const auto& t : triangles)
    for (uint32_t v : t) conn->SetValue(k++, v);
  set_cells(grid, VTK_TRIANGLE, 3, conn);
  add_field_data(grid, field);
  write_grid(path, grid);
}

void write_lines_vtu(const fs::path& path, Span<Vec3> points, Span<SegmentIndices> segments,
                     const std::vector<ScalarField>& cell_fields, const FieldData& field) {
  if ((points.size > 0 && !points.data) || (segments.size > 0 && !segments.data))
    throw std::invalid_argument("line frame without data");
  std::set<std::string> names;
  check_all("cell array", names, cell_fields, segments.size);
  for (const auto& s : segments)
    for (uint32_t v : s)
      if (v >= points.size)
        throw std::invalid_argument("line segment refers to point " + std::to_string(v) + " of " +
                                    std::to_string(points.size));

  vtkNew<vtkUnstructuredGrid> grid;
  grid->SetPoints(float64_points(wrap<vtkDoubleArray>("Points", points.data, points.size, 3)));
  vtkNew<vtkIdTypeArray> conn;
  conn->SetNumberOfValues(static_cast<vtkIdType>(2 * segments.size));
  vtkIdType k = 0;
  for (const auto& s : segments)
    for (uint32_t v : s) conn->SetValue(k++, v);
  set_cells(grid, VTK_LINE, 2, conn);
  vtkCellData* cd = grid->GetCellData();
  for (const auto& f : cell_fields)
    cd->AddArray(wrap<vtkDoubleArray>(f.name, f.data, segments.size, 1));
  add_field_data(grid, field);
  write_grid(path, grid);
}

}  // namespace pellet::io
