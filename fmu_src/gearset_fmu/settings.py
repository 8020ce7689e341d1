"""Build-time settings of an FMU: its planet count and design defaults.

The build rewrites this file in the FMU's own copy of the package (``--planets N``, ``--set``),
so the settings are part of the model hash: FMUs built for different counts never share a cache.
"""

#: planet pairs N the FMU's outputs are declared for
N_PLANETS = 3
#: design fields (RavigneauxDesign) whose defaults the FMU's parameters start from, besides N
DESIGN_DEFAULTS: dict = {}
