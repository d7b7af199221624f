#pragma once

// The one reader of genomes written as text, for every robot: `--params "..."` and
// `--params-file FILE` (README.md, "Numbers and comments in text inputs").
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace ite {

/// What a robot's genome text holds.
struct GenomeText {
  std::size_t genome_dim{0};  ///< the genes, each a number in [0, 1]
  /// also accepted: lines of this many numbers whose first `prefixed_dim - genome_dim` are not
  /// genes and may be any number (the hexapod's 2015 archive layout: 6 descriptor values, the
  /// fitness, the 36 parameters); 0: none
  std::size_t prefixed_dim{0};
  /// what the genes are, after "expected N" in messages (e.g. "joint commands in [0, 1]")
  std::string what{"parameters in [0, 1]"};
};

/// One genome of a file, with the line it came from (1-based).
struct GenomeLine {
  int line{0};
  std::vector<double> genome;
};

/// Parses one genome: numbers separated by whitespace or commas, each in the number grammar of
/// `parse_real`; the genes must be in [0, 1].
/// @param source names the input in messages ("--params", "FILE:LINE")
/// @throws ite::ConfigError "SOURCE: found N numbers, expected DIM WHAT",
///         "SOURCE: value K ('TOKEN') is not a number" or
///         "SOURCE: parameter pI = 'TOKEN', expected a number in [0, 1]"
[[nodiscard]] std::vector<double> parse_genome_text(std::string_view text,
                                                    std::string_view source,
                                                    const GenomeText& format);

/// Reads a file of one genome per line (`parse_genome_text`). '#' starts a comment that runs to
/// the end of its line, wherever it is (`strip_comment`); blank lines are skipped.
/// @throws ite::IoError "PATH: cannot open the parameters file" (or a read error);
///         ite::ConfigError naming PATH:LINE on a bad line, or PATH when no line holds a genome
[[nodiscard]] std::vector<GenomeLine> read_genome_file(const std::filesystem::path& path,
                                                       const GenomeText& format);

}  // namespace ite
