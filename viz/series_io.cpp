#include "viz/series_io.hpp"

#include <vtkCallbackCommand.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdList.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "src/io/frame_schema.hpp"  // the frames' array names (shared with the writer)

namespace fs = std::filesystem;

namespace pellet::viz {

namespace {

// Collects the messages of vtkErrorMacro raised by one VTK object (instead of printing them).
struct ErrorCatcher {
  std::string messages;
  vtkNew<vtkCallbackCommand> cb;
  explicit ErrorCatcher(vtkObject* obj) {
    cb->SetClientData(this);
    cb->SetCallback([](vtkObject*, unsigned long, void* self, void* msg) {
      auto* me = static_cast<ErrorCatcher*>(self);
      if (msg)
        me->messages +=
            std::string(me->messages.empty() ? "" : "; ") + static_cast<const char*>(msg);
    });
    obj->AddObserver(vtkCommand::ErrorEvent, cb);
  }
};

std::string trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

void require_file(const std::string& path, const char* what) {
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw std::runtime_error(std::string(what) + " " + path + ": no such file");
  if (fs::is_directory(path, ec))
    throw std::runtime_error(std::string(what) + " " + path + ": is a directory, not a file");
  if (fs::file_size(path, ec) == 0)
    throw std::runtime_error(std::string(what) + " " + path + ": file is empty");
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const std::string& path, const char* what) {
  require_file(path, what);
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  ErrorCatcher errors(reader);
  reader->SetFileName(path.c_str());
  reader->Update();
  if (!errors.messages.empty() || reader->GetErrorCode() != 0 || !reader->GetOutput())
    throw std::runtime_error(std::string(what) + " " + path + ": not a readable VTU file" +
                             (errors.messages.empty() ? "" : " (" + trim(errors.messages) + ")"));
  vtkSmartPointer<vtkUnstructuredGrid> out = reader->GetOutput();
  return out;
}

vtkDataArray* point_array(vtkUnstructuredGrid* ug, const char* name, int components,
                          const std::string& path, bool required) {
  vtkDataArray* a = ug->GetPointData()->GetArray(name);
  if (!a) {
    if (required) throw std::runtime_error(path + ": missing point array '" + name + "'");
    return nullptr;
  }
  if (a->GetNumberOfComponents() != components)
    throw std::runtime_error(path + ": point array '" + name + "' has " +
                             std::to_string(a->GetNumberOfComponents()) + " components, expected " +
                             std::to_string(components));
  if (a->GetNumberOfTuples() != ug->GetNumberOfPoints())
    throw std::runtime_error(path + ": point array '" + name + "' has " +
                             std::to_string(a->GetNumberOfTuples()) + " values for " +
                             std::to_string(ug->GetNumberOfPoints()) + " points");
  return a;
}

template <class T>
void read_scalars(vtkDataArray* a, std::vector<T>& out) {
  if (!a) return;
  out.resize(a->GetNumberOfTuples());
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
    out[i] = static_cast<T>(a->GetComponent(i, 0));
}

void read_vectors(vtkDataArray* a, std::vector<Vec3>& out) {
  if (!a) return;
  out.resize(a->GetNumberOfTuples());
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
    out[i] = {a->GetComponent(i, 0), a->GetComponent(i, 1), a->GetComponent(i, 2)};
}

bool field_value(vtkUnstructuredGrid* ug, const char* name, int components, double* out) {
  vtkFieldData* fd = ug->GetFieldData();
  vtkDataArray* a = fd ? fd->GetArray(name) : nullptr;
  if (!a || a->GetNumberOfTuples() < 1 ||
      a->GetNumberOfComponents() * a->GetNumberOfTuples() < components)
    return false;
  for (int c = 0; c < components; ++c)
    out[c] =
        a->GetNumberOfComponents() >= components ? a->GetComponent(0, c) : a->GetComponent(c, 0);
  return true;
}

vtkSmartPointer<vtkPoints> make_points(const std::vector<Vec3>& p) {
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(static_cast<vtkIdType>(p.size()));
  for (size_t i = 0; i < p.size(); ++i)
    pts->SetPoint(static_cast<vtkIdType>(i), p[i].x, p[i].y, p[i].z);
  return pts;
}

void add_field(vtkUnstructuredGrid* ug, const char* name, const std::vector<double>& values) {
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(static_cast<int>(values.size()));
  a->SetNumberOfTuples(1);
  for (size_t c = 0; c < values.size(); ++c) a->SetComponent(0, static_cast<int>(c), values[c]);
  ug->GetFieldData()->AddArray(a);
}

template <class Array, class T>
void add_scalars(vtkUnstructuredGrid* ug, const char* name, const std::vector<T>& v, size_t n) {
  if (v.empty()) return;
  if (v.size() != n)
    throw std::runtime_error(std::string("array '") + name + "' has the wrong length");
  vtkNew<Array> a;
  a->SetName(name);
  a->SetNumberOfValues(static_cast<vtkIdType>(n));
  for (size_t i = 0; i < n; ++i) a->SetValue(static_cast<vtkIdType>(i), v[i]);
  ug->GetPointData()->AddArray(a);
}

void add_vectors(vtkUnstructuredGrid* ug, const char* name, const std::vector<Vec3>& v, size_t n) {
  if (v.empty()) return;
  if (v.size() != n)
    throw std::runtime_error(std::string("array '") + name + "' has the wrong length");
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(static_cast<vtkIdType>(n));
  for (size_t i = 0; i < n; ++i) a->SetTuple3(static_cast<vtkIdType>(i), v[i].x, v[i].y, v[i].z);
  ug->GetPointData()->AddArray(a);
}

void write_ug(vtkUnstructuredGrid* ug, const std::string& path) {
  vtkNew<vtkXMLUnstructuredGridWriter> w;
  ErrorCatcher errors(w);
  w->SetFileName(path.c_str());
  w->SetInputData(ug);
  if (!w->Write() || !errors.messages.empty())
    throw std::runtime_error("cannot write " + path + ": " + trim(errors.messages));
}

}  // namespace

std::vector<SeriesEntry> read_pvd(const std::string& pvd_path) {
  require_file(pvd_path, "PVD collection");
  vtkNew<vtkXMLDataParser> parser;
  ErrorCatcher errors(parser);
  parser->SetFileName(pvd_path.c_str());
  if (!parser->Parse() || !parser->GetRootElement())
    throw std::runtime_error("PVD collection " + pvd_path + ": not valid XML" +
                             (errors.messages.empty() ? "" : " (" + trim(errors.messages) + ")"));
  vtkXMLDataElement* root = parser->GetRootElement();
  const char* type = root->GetAttribute("type");
  if (std::string(root->GetName()) != "VTKFile" || !type || std::string(type) != "Collection")
    throw std::runtime_error("PVD collection " + pvd_path +
                             ": root element is not <VTKFile type=\"Collection\">");
  vtkXMLDataElement* coll = root->FindNestedElementWithName("Collection");
  if (!coll) throw std::runtime_error("PVD collection " + pvd_path + ": no <Collection> element");
  const fs::path base = fs::path(pvd_path).parent_path();
  std::vector<SeriesEntry> out;
  for (int i = 0; i < coll->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* e = coll->GetNestedElement(i);
    if (std::string(e->GetName()) != "DataSet") continue;
    const char* file = e->GetAttribute("file");
    if (!file || !*file)
      throw std::runtime_error("PVD collection " + pvd_path + ": <DataSet> number " +
                               std::to_string(i) + " has no 'file' attribute");
    double t = 0;
    if (!e->GetScalarAttribute("timestep", t))
      throw std::runtime_error("PVD collection " + pvd_path + ": <DataSet file=\"" + file +
                               "\"> has no numeric 'timestep' attribute");
    fs::path f(file);
    if (f.is_relative()) f = base / f;
    out.push_back({t, f.lexically_normal().string()});
  }
  if (out.empty()) throw std::runtime_error("PVD collection " + pvd_path + ": lists no <DataSet>");
  std::stable_sort(out.begin(), out.end(),
                   [](const SeriesEntry& a, const SeriesEntry& b) { return a.time < b.time; });
  return out;
}

RunSeries open_run(const std::string& path) {
  std::error_code ec;
  fs::path p(path);
  RunSeries run;
  fs::path particles;
  if (fs::is_directory(p, ec)) {
    particles = p / "particles.pvd";
    if (!fs::exists(particles, ec))
      throw std::runtime_error("run directory " + path + ": no particles.pvd in it");
  } else {
    if (!fs::exists(p, ec)) throw std::runtime_error(path + ": no such file or directory");
    particles = p;
  }
  run.dir = particles.parent_path().string();
  if (run.dir.empty()) run.dir = ".";
  run.particles = read_pvd(particles.string());
  const fs::path dir(run.dir);
  if (fs::exists(dir / "pan.pvd", ec)) run.pan = read_pvd((dir / "pan.pvd").string());
  if (fs::exists(dir / "bridges.pvd", ec)) run.bridges = read_pvd((dir / "bridges.pvd").string());
  return run;
}

ParticleFrame read_particle_frame(const std::string& vtu_path, double fallback_time) {
  auto ug = read_vtu(vtu_path, "particle file");
  ParticleFrame f;
  f.source = vtu_path;
  const vtkIdType n = ug->GetNumberOfPoints();
  f.position.resize(n);
  for (vtkIdType i = 0; i < n; ++i) {
    double x[3];
    ug->GetPoint(i, x);
    f.position[i] = {x[0], x[1], x[2]};
  }
  read_scalars(point_array(ug, frame::kRadius, 1, vtu_path, true), f.radius);
  read_scalars(point_array(ug, frame::kId, 1, vtu_path, false), f.id);
  read_scalars(point_array(ug, frame::kSizeClass, 1, vtu_path, false), f.size_class);
  read_vectors(point_array(ug, frame::kVelocity, 3, vtu_path, false), f.velocity);
  read_vectors(point_array(ug, frame::kAngularVelocity, 3, vtu_path, false), f.angular_velocity);
  read_vectors(point_array(ug, frame::kForce, 3, vtu_path, false), f.force);
  read_scalars(point_array(ug, frame::kCoordination, 1, vtu_path, false), f.coordination);
  read_scalars(point_array(ug, frame::kBridges, 1, vtu_path, false), f.bridges);
  read_scalars(point_array(ug, frame::kWall, 1, vtu_path, false), f.wall);
  double v[3];
  f.time = field_value(ug, frame::kTime, 1, v) ? v[0] : fallback_time;
  const bool tilt = field_value(ug, frame::kPanTilt, 1, v);
  if (tilt) f.pan_tilt = v[0];
  if (field_value(ug, frame::kPanPhase, 1, v)) f.pan_phase = v[0];
  const bool origin = field_value(ug, frame::kPanOrigin, 3, v);
  if (origin) f.pan_origin = {v[0], v[1], v[2]};
  f.has_pan_pose = tilt && origin;
  // Particles the simulator took out of the run (spilled over the rim) sit parked 100 m below
  // the pan; series written before it left them out of the frames still hold them.
  if (f.has_pan_pose) {
    std::vector<char> keep(f.size());
    for (size_t i = 0; i < f.size(); ++i) keep[i] = f.position[i].z > f.pan_origin.z - kParkedDepth;
    f.parked_left_out = size_t(std::count(keep.begin(), keep.end(), 0));
    if (f.parked_left_out) {
      const size_t n = f.size();
      auto drop = [&](auto& a) {
        if (a.size() != n) return;
        size_t o = 0;
        for (size_t i = 0; i < n; ++i)
          if (keep[i]) a[o++] = a[i];
        a.resize(o);
      };
      drop(f.radius), drop(f.id), drop(f.size_class), drop(f.velocity);
      drop(f.angular_velocity), drop(f.force), drop(f.coordination), drop(f.bridges);
      drop(f.position);
    }
  }
  return f;
}

TriMesh read_pan_mesh(const std::string& vtu_path) {
  auto ug = read_vtu(vtu_path, "pan mesh file");
  TriMesh m;
  m.points.resize(ug->GetNumberOfPoints());
  for (vtkIdType i = 0; i < ug->GetNumberOfPoints(); ++i) {
    double x[3];
    ug->GetPoint(i, x);
    m.points[i] = {x[0], x[1], x[2]};
  }
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < ug->GetNumberOfCells(); ++c) {
    ug->GetCellPoints(c, ids);
    const int type = ug->GetCellType(c);
    if ((type == VTK_TRIANGLE || type == VTK_POLYGON || type == VTK_QUAD) &&
        ids->GetNumberOfIds() >= 3)
      for (vtkIdType k = 1; k + 1 < ids->GetNumberOfIds(); ++k)
        m.triangles.push_back({static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(k)),
                               static_cast<int>(ids->GetId(k + 1))});
  }
  if (m.triangles.empty())
    throw std::runtime_error("pan mesh file " + vtu_path + ": has no triangle cells");
  return m;
}

LineSet read_lines(const std::string& vtu_path) {
  auto ug = read_vtu(vtu_path, "bridge file");
  LineSet s;
  s.points.resize(ug->GetNumberOfPoints());
  for (vtkIdType i = 0; i < ug->GetNumberOfPoints(); ++i) {
    double x[3];
    ug->GetPoint(i, x);
    s.points[i] = {x[0], x[1], x[2]};
  }
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < ug->GetNumberOfCells(); ++c) {
    ug->GetCellPoints(c, ids);
    for (vtkIdType k = 0; k + 1 < ids->GetNumberOfIds(); ++k)
      s.lines.push_back({static_cast<int>(ids->GetId(k)), static_cast<int>(ids->GetId(k + 1))});
  }
  return s;
}

void require_arrays(const ParticleFrame& f, const std::vector<std::string>& names) {
  const std::string src =
      f.source.empty() ? std::string("frame at t = ") + std::to_string(f.time) : f.source;
  for (const auto& name : names) {
    bool ok = true;
    if (name == frame::kRadius)
      ok = f.radius.size() == f.size();
    else if (name == frame::kId)
      ok = f.id.size() == f.size();
    else if (name == frame::kSizeClass)
      ok = f.size_class.size() == f.size();
    else if (name == frame::kVelocity)
      ok = f.velocity.size() == f.size();
    else if (name == frame::kWall)
      ok = f.wall.size() == f.size();
    else if (name == frame::kPanTilt || name == frame::kPanOrigin)
      ok = f.has_pan_pose;
    else
      throw std::logic_error("require_arrays: unknown array " + name);
    if (!ok) {
      const bool field = name == frame::kPanTilt || name == frame::kPanOrigin;
      throw std::runtime_error(src + ": missing " + (field ? "field data" : "point array") + " '" +
                               name + "'");
    }
  }
}

void write_particle_vtu(const ParticleFrame& f, const std::string& path, bool id_int64) {
  vtkNew<vtkUnstructuredGrid> ug;
  const size_t n = f.size();
  ug->SetPoints(make_points(f.position));
  ug->Allocate(static_cast<vtkIdType>(n));
  for (size_t i = 0; i < n; ++i) {
    vtkIdType id = static_cast<vtkIdType>(i);
    ug->InsertNextCell(VTK_VERTEX, 1, &id);
  }
  if (id_int64)
    add_scalars<vtkTypeInt64Array>(ug, frame::kId, f.id, n);
  else
    add_scalars<vtkIntArray>(ug, frame::kId, f.id, n);
  add_scalars<vtkDoubleArray>(ug, frame::kRadius, f.radius, n);
  add_scalars<vtkIntArray>(ug, frame::kSizeClass, f.size_class, n);
  add_vectors(ug, frame::kVelocity, f.velocity, n);
  add_vectors(ug, frame::kAngularVelocity, f.angular_velocity, n);
  add_vectors(ug, frame::kForce, f.force, n);
  add_scalars<vtkIntArray>(ug, frame::kCoordination, f.coordination, n);
  add_scalars<vtkIntArray>(ug, frame::kBridges, f.bridges, n);
  add_scalars<vtkIntArray>(ug, frame::kWall, f.wall, n);
  add_field(ug, frame::kTime, {f.time});
  if (f.has_pan_pose) {
    add_field(ug, frame::kPanTilt, {f.pan_tilt});
    add_field(ug, frame::kPanPhase, {f.pan_phase});
    add_field(ug, frame::kPanOrigin, {f.pan_origin.x, f.pan_origin.y, f.pan_origin.z});
  }
  write_ug(ug, path);
}

void write_pan_vtu(const TriMesh& mesh, const std::string& path, double time) {
  vtkNew<vtkUnstructuredGrid> ug;
  ug->SetPoints(make_points(mesh.points));
  ug->Allocate(static_cast<vtkIdType>(mesh.triangles.size()));
  for (const auto& t : mesh.triangles) {
    vtkIdType ids[3] = {t[0], t[1], t[2]};
    ug->InsertNextCell(VTK_TRIANGLE, 3, ids);
  }
  add_field(ug, frame::kTime, {time});
  write_ug(ug, path);
}

void write_pvd(const std::vector<SeriesEntry>& entries, const std::string& pvd_path) {
  std::ofstream out(pvd_path);
  if (!out) throw std::runtime_error("cannot write " + pvd_path);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  const fs::path base = fs::path(pvd_path).parent_path();
  for (const auto& e : entries) {
    char t[32];
    std::snprintf(t, sizeof t, "%.9g", e.time);
    fs::path f(e.file);
    const std::string rel = f.is_absolute() ? fs::relative(f, base).string() : e.file;
    out << "    <DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << rel << "\"/>\n";
  }
  out << "  </Collection>\n</VTKFile>\n";
  if (!out) throw std::runtime_error("cannot write " + pvd_path);
}

void write_run(const std::string& dir, const std::vector<ParticleFrame>& frames,
               const std::vector<TriMesh>& pan) {
  fs::create_directories(dir);
  std::vector<SeriesEntry> pe, me;
  for (size_t k = 0; k < frames.size(); ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "particles_%06zu.vtu", k);
    write_particle_vtu(frames[k], (fs::path(dir) / name).string());
    pe.push_back({frames[k].time, name});
    if (!pan.empty()) {
      std::snprintf(name, sizeof name, "pan_%06zu.vtu", k);
      write_pan_vtu(pan[std::min(k, pan.size() - 1)], (fs::path(dir) / name).string(),
                    frames[k].time);
      me.push_back({frames[k].time, name});
    }
  }
  write_pvd(pe, (fs::path(dir) / "particles.pvd").string());
  if (!me.empty()) write_pvd(me, (fs::path(dir) / "pan.pvd").string());
}

}  // namespace pellet::viz
