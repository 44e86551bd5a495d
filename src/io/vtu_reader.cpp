#include "io/vtu_reader.hpp"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkErrorCode.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkVariant.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <stdexcept>

namespace pellet::io {

namespace fs = std::filesystem;

namespace {

// VTK XML type names (the `type=` attribute) for the data types the readers produce.
std::string xml_type_name(int vtk_type, int size) {
  switch (vtk_type) {
    case VTK_FLOAT:
    case VTK_DOUBLE:
      return "Float" + std::to_string(8 * size);
    case VTK_UNSIGNED_CHAR:
    case VTK_UNSIGNED_SHORT:
    case VTK_UNSIGNED_INT:
    case VTK_UNSIGNED_LONG:
    case VTK_UNSIGNED_LONG_LONG:
      return "UInt" + std::to_string(8 * size);
    default:
      return "Int" + std::to_string(8 * size);
  }
}

VtuArray convert(vtkDataArray* a) {
  VtuArray out;
  out.name = a->GetName() ? a->GetName() : "";
  out.type = xml_type_name(a->GetDataType(), a->GetDataTypeSize());
  out.components = a->GetNumberOfComponents();
  out.tuples = static_cast<std::size_t>(a->GetNumberOfTuples());
  const vtkIdType n = a->GetNumberOfValues();
  if (a->GetDataType() == VTK_FLOAT || a->GetDataType() == VTK_DOUBLE) {
    out.reals.resize(n);
    for (vtkIdType k = 0; k < n; ++k)
      out.reals[k] = a->GetComponent(k / out.components, k % out.components);
  } else {
    out.integers.resize(n);
    // GetVariantValue keeps 64-bit integers exact (GetComponent goes through double).
    for (vtkIdType k = 0; k < n; ++k) out.integers[k] = a->GetVariantValue(k).ToTypeInt64();
  }
  return out;
}

std::vector<VtuArray> convert_all(vtkFieldData* fd) {
  std::vector<VtuArray> out;
  for (int i = 0; i < fd->GetNumberOfArrays(); ++i)
    if (vtkDataArray* a = fd->GetArray(i)) out.push_back(convert(a));
  return out;
}

const VtuArray* find(const std::vector<VtuArray>& v, const std::string& name) {
  for (const auto& a : v)
    if (a.name == name) return &a;
  return nullptr;
}

}  // namespace

const VtuArray* VtuContents::point_array(const std::string& n) const { return find(point_data, n); }
const VtuArray* VtuContents::cell_array(const std::string& n) const { return find(cell_data, n); }
const VtuArray* VtuContents::field_array(const std::string& n) const { return find(field_data, n); }

VtuContents read_vtu(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw std::runtime_error("cannot read '" + path.string() + "': no such file");
  vtkNew<vtkXMLUnstructuredGridReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  if (r->GetErrorCode() != vtkErrorCode::NoError || g == nullptr)
    throw std::runtime_error("cannot read '" + path.string() + "': VTK reader failed");

  VtuContents c;
  if (vtkPoints* p = g->GetPoints()) {
    c.points_type = xml_type_name(p->GetDataType(), p->GetData()->GetDataTypeSize());
    c.points.resize(static_cast<std::size_t>(p->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < p->GetNumberOfPoints(); ++i) {
      double x[3];
      p->GetPoint(i, x);
      c.points[i] = {x[0], x[1], x[2]};
    }
  }
  if (vtkCellArray* cells = g->GetCells()) {
    const vtkIdType n_cells = cells->GetNumberOfCells();
    c.cell_types.resize(n_cells);
    for (vtkIdType i = 0; i < n_cells; ++i) c.cell_types[i] = g->GetCellType(i);
    c.offsets.resize(n_cells + 1);
    for (vtkIdType i = 0; i <= n_cells; ++i)
      c.offsets[i] = cells->GetOffsetsArray()->GetVariantValue(i).ToTypeInt64();
    c.connectivity.resize(cells->GetNumberOfConnectivityIds());
    for (std::size_t k = 0; k < c.connectivity.size(); ++k)
      c.connectivity[k] = cells->GetConnectivityArray()->GetVariantValue(k).ToTypeInt64();
  }
  c.point_data = convert_all(g->GetPointData());
  c.cell_data = convert_all(g->GetCellData());
  c.field_data = convert_all(g->GetFieldData());
  return c;
}

}  // namespace pellet::io
