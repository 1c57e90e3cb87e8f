/* ----------------------------------------------------------------------
   Registers fix mbs_flow with a running LAMMPS (plugin load FILE, or
   auto-load from LAMMPS_PLUGIN_PATH). Not needed for in-tree builds.

   The LAMMPS wheel ships neither lammpsplugin.h nor version.h: the
   registration struct below follows the layout of LAMMPS's lammpsplugin.h,
   and the version string is taken from the LAMMPS instance that loads us.
------------------------------------------------------------------------- */

#include "fix_mbs_flow.h"
#include "lammps.h"

using namespace LAMMPS_NS;

extern "C" {
typedef void *(lammpsplugin_factory1) (void *);
typedef void *(lammpsplugin_factory2) (void *, int, char **);

typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
}

static Fix *mbs_flow_creator(LAMMPS *lmp, int argc, char **argv)
{ return new FixMbsFlow(lmp, argc, argv); }

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;

  plugin.version = static_cast<LAMMPS *>(lmp)->version;
  plugin.style = "fix";
  plugin.name = "mbs_flow";
  plugin.info = "fix mbs_flow: fluid forcing of the movable-bed simulator v0.1";
  plugin.author = "movable-bed-simulator developers";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &mbs_flow_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);
}
