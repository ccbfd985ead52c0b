#pragma once

// tendril-cli commands that live in their own files. Each takes the whole
// argv (argv[1] is the command) and returns the exit code.

namespace tendril::cli {

/// `tendril-cli mcap info FILE`: prints topics, types, counts, duration and
/// rates. Exit 0, or 2 (with the error) for an invalid file.
int McapInfoCommand(int argc, char** argv);

/// `tendril-cli mcap recover FILE [--out F]`: rebuilds a valid file from
/// every complete chunk. Exit 0 when something was recovered, 2 if not.
int McapRecoverCommand(int argc, char** argv);

/// `tendril-cli record --out FILE.mcap [TOPIC ...]`: records rt/tendril/
/// topics to MCAP until SIGINT/SIGTERM. Exit 0, or 2 on error.
int RecordCommand(int argc, char** argv);

/// `tendril-cli play FILE.mcap [...]`: republishes a recording on DDS.
/// Exit 0, 1 if samples were refused or unacknowledged, 2 on error.
int PlayCommand(int argc, char** argv);

/// `tendril-cli replay FILE.mcap --out RESULT.json [...]`: lockstep replay
/// of a recorded grasp. Exit 0 when the knots equal the recorded ones, 1
/// when they differ, 2 on bad input.
int ReplayCommand(int argc, char** argv);

}  // namespace tendril::cli
