# The benchmarks are subcommands of the dempnm executable (dempnm bench dem|pnm); this folder keeps
# the peer-code inputs (LAMMPS) and the scripts that run both side by side.
