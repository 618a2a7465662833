// record_writer_impl.hpp — RecordWriter's state, shared by the writer
// (record_writer.cpp) and its resume (record_resume.cpp); engine-internal.
#pragma once

#include <string>
#include <vector>

#include "io/h5.hpp"
#include "io/record_layout.hpp"
#include "rubble/record.hpp"

namespace rubble {

struct RecordWriter::Impl {
  std::string path, partial;
  h5::Where w;
  h5::Id file;
  FrameFields fields;
  int n = 0;
  int frames = 0;
  bool closed = false;
  bool checkpointed = false;                    // the sidecar checkpoint file exists
  std::vector<std::int64_t> frame_checkpoints;  // frames with a frame checkpoint file
  std::int64_t last_step = -1;                  // step of the last appended frame
  h5::Id contact_mtype;                         // packed native compound type of rubble::Contact
  std::vector<unsigned char> contact_rows;      // packed rows of one frame (reused)
  h5::Id frames_flushed;                        // dataset /frames_flushed: frames complete on disk

  h5::Appendable time, step;
  h5::Appendable arrays[std::size(io::kFrameArrays)];  // x, y, ... in kFrameArrays order
  h5::Appendable stress, coordination;
  h5::Appendable contacts, contact_offset, contact_count;

  void close_datasets() {
    for (h5::Appendable* a :
         {&time, &step, &stress, &coordination, &contacts, &contact_offset, &contact_count}) {
      a->close();
    }
    for (h5::Appendable& a : arrays) a.close();
    frames_flushed.reset();
  }
  void flush() { h5::check_status(H5Fflush(file, H5F_SCOPE_LOCAL), w, "flush"); }
  // Commits the frame count after the frames' data and index are on disk:
  // an in-place rewrite of the 8 raw bytes of a contiguous dataset, which
  // touches no metadata, so a kill during the preceding flush leaves the
  // old count and never exposes a frame whose metadata reached the disk
  // only in part. (The count used to be a root attribute; with the root's
  // ~50 attributes in dense storage, rewriting it under SWMR changed the
  // attribute heap, and a kill inside that rewrite could leave a root whose
  // attributes cannot be read: bench/results/kill-campaign-2026-12-20.txt.)
  void commit_frames() {
    const auto v = static_cast<std::int64_t>(frames);
    h5::check_status(H5Dwrite(frames_flushed, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v),
                     w, "update frames_flushed");
    flush();
  }
  void open_frames_flushed() {
    frames_flushed = h5::Id(
        h5::check(H5Dopen2(file, io::kFramesFlushed, H5P_DEFAULT), w, "open frames_flushed"));
  }
};

namespace io {
// Creates /frames (every dataset empty) in r.file for r.fields and r.n.
void create_frames(RecordWriter::Impl& r);
// Writes the /frames_flushed dataset (r.frames), flushes and switches
// r.file to SWMR writing, then reopens the dataset to commit frames with.
void start_swmr(RecordWriter::Impl& r);
// Removes the checkpoint files and temporary files an earlier run of the
// record at `path` left (not the record or its .partial).
void remove_leftovers(const std::string& path);
}  // namespace io

}  // namespace rubble
