#pragma once

#include <stdexcept>
#include <string>

#include "tendril/model/scene.h"

namespace tendril::planner {

/// A scene file that breaks scene-format.md; nothing may be planned from it.
///
/// what() is "FILE:LINE: KEY: what is wrong". LINE is 1-based. KEY is the
/// dotted path of the offending key with 0-based list indices in brackets,
/// as in `arm.sections[2].radius` (the third section, which reports number
/// 3). For a missing key, LINE is that of the mapping that lacks it; for a
/// YAML syntax error KEY is `yaml`; when the file cannot be opened the
/// message is "FILE: cannot open the scene file" (line() is 0).
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& file, int line, const std::string& key,
             const std::string& problem);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_;
  int line_;
  std::string key_;
  std::string problem_;
};

/// Reads and validates a `tendril-scene/1` file; meshes are resolved against
/// the file's folder first (see ResolveMeshPath).
///
/// Throws SceneError on any breach of the format, including mesh files that
/// are missing, unreadable or hold no triangle.
Scene LoadScene(const std::string& path);

/// Parses scene text as if it were the file `source_name` in `base_dir`.
///
/// source_name is used in messages and as Scene::source_path; base_dir is the
/// first folder mesh paths are resolved against. Throws SceneError.
Scene ParseScene(const std::string& yaml_text, const std::string& source_name,
                 const std::string& base_dir);

}  // namespace tendril::planner
