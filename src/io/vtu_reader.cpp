#include "io/vtu_reader.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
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
#include <type_traits>

#include "io/input_file.hpp"

namespace pellet::io {

namespace fs = std::filesystem;

static_assert(cell::kVertex == VTK_VERTEX && cell::kLine == VTK_LINE &&
                  cell::kTriangle == VTK_TRIANGLE && cell::kPolygon == VTK_POLYGON &&
                  cell::kQuad == VTK_QUAD,
              "cell type codes of vtu_reader.hpp");

namespace {

// Collects the messages of vtkErrorMacro raised by one VTK object (instead of printing them).
struct ErrorCatcher {
  std::string messages;
  vtkNew<vtkCallbackCommand> cb;
  explicit ErrorCatcher(vtkObject* obj) {
    cb->SetClientData(this);
    cb->SetCallback([](vtkObject*, unsigned long, void* self, void* msg) {
      auto* me = static_cast<ErrorCatcher*>(self);
      if (msg) me->messages += (me->messages.empty() ? "" : "; ") + trim(static_cast<char*>(msg));
    });
    obj->AddObserver(vtkCommand::ErrorEvent, cb);
  }
  static std::string trim(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    return s;
  }
};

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

template <class T, class V>
void copy_values(const V* values, std::vector<T>& out) {
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = static_cast<T>(values[k]);
}

// The values of `a` (components interleaved), converted to T: 64-bit integers stay exact
// (vtkDataArray::GetComponent would go through double).
template <class T>
std::vector<T> values_as(vtkDataArray* a) {
  std::vector<T> out(static_cast<std::size_t>(a->GetNumberOfValues()));
  if (out.empty()) return out;
  switch (a->GetDataType()) {
    vtkTemplateMacro(copy_values(static_cast<const VTK_TT*>(a->GetVoidPointer(0)), out));
    default:  // not a plain numeric array: value by value through vtkVariant
      for (std::size_t k = 0; k < out.size(); ++k) {
        const vtkVariant v = a->GetVariantValue(static_cast<vtkIdType>(k));
        if constexpr (std::is_integral_v<T>)
          out[k] = static_cast<T>(v.ToTypeInt64());
        else
          out[k] = static_cast<T>(v.ToDouble());
      }
  }
  return out;
}

VtuArray convert(vtkDataArray* a) {
  VtuArray out;
  out.name = a->GetName() ? a->GetName() : "";
  out.type = xml_type_name(a->GetDataType(), a->GetDataTypeSize());
  out.components = a->GetNumberOfComponents();
  out.tuples = static_cast<std::size_t>(a->GetNumberOfTuples());
  if (a->GetDataType() == VTK_FLOAT || a->GetDataType() == VTK_DOUBLE)
    out.reals = values_as<double>(a);
  else
    out.integers = values_as<int64_t>(a);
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
  check_input_file(path);
  vtkNew<vtkXMLUnstructuredGridReader> r;
  ErrorCatcher errors(r);
  r->SetFileName(path.c_str());
  r->Update();
  vtkUnstructuredGrid* g = r->GetOutput();
  if (!errors.messages.empty() || r->GetErrorCode() != vtkErrorCode::NoError || g == nullptr)
    throw std::runtime_error("cannot read '" + path.string() + "': not a readable VTU file" +
                             (errors.messages.empty() ? "" : " (" + errors.messages + ")"));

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
    c.offsets = values_as<int64_t>(cells->GetOffsetsArray());
    c.connectivity = values_as<int64_t>(cells->GetConnectivityArray());
  }
  c.point_data = convert_all(g->GetPointData());
  c.cell_data = convert_all(g->GetCellData());
  c.field_data = convert_all(g->GetFieldData());
  return c;
}

}  // namespace pellet::io
