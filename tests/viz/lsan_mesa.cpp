// Sanitizer builds only: Mesa's GL driver (dlopen'ed by libGLX_mesa for Xvfb's GLX, and
// dlclose'd at exit) keeps a few small allocations for the life of the process. Once unloaded
// they show up as leaks from "<unknown module>", which no suppression can name. We load the
// driver once more with RTLD_NODELETE, so that it stays mapped, LeakSanitizer can name it, and the
// suppressions below apply. No effect on normal builds (the hook is only read by LSan).
#include <dlfcn.h>

#include <initializer_list>

#if defined(__SANITIZE_ADDRESS__)
namespace {
struct KeepMesaLoaded {
  KeepMesaLoaded() {
    for (const char* lib : {"/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so", "libLLVM-15.so.1",
                            "libGLX_mesa.so.0", "libglapi.so.0"})
      dlopen(lib, RTLD_LAZY | RTLD_NODELETE | RTLD_GLOBAL);
  }
} keep_mesa_loaded;
}  // namespace
#endif

extern "C" const char* __lsan_default_suppressions() {
  return "leak:swrast_dri.so\n"
         "leak:libgallium\n"
         "leak:libLLVM\n"
         "leak:libGLX_mesa.so\n"
         "leak:libglapi.so\n"
         "leak:libX11.so\n";
}
