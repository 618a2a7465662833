// rubble/export.hpp — a record's frames in the formats that particle viewers
// and analysis tools read (`rubble export`): H5MD 1.1 (OVITO, MDAnalysis,
// pyh5md), a LAMMPS dump (read_dump, rerun; OVITO) and extended XYZ (OVITO,
// ASE). The plane is z = 0; rows follow the record's particle order.
//
// Each writes every `every`-th frame (>= 1), frame 0 first, as
// <path>.partial and renames it into place: a failed export leaves no file
// at path. Each returns the number of frames written and throws
// rubble::Error naming the file and the reason.
#pragma once

#include <string>

#include "rubble/record.hpp"

namespace rubble {

// H5MD 1.1 with the units module (layout: docs/hdf5-schema.md, "Other
// formats");
// author: the h5md/author name.
int write_h5md(const RecordReader& rec, const std::string& path, int every,
               const std::string& author);

// LAMMPS dump ("atom" custom columns id type x y z vx vy vz fx fy fz radius
// omegaz mass, ids 1-based): one snapshot per frame, the box the frame's
// bounding box grown by the largest radius (non-periodic: ff).
int write_lammps_dump(const RecordReader& rec, const std::string& path, int every);

// Extended XYZ: the count, a comment line with Properties= naming the
// columns, then one row per particle.
int write_xyz(const RecordReader& rec, const std::string& path, int every);

}  // namespace rubble
