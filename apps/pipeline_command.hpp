#pragma once
// `voidwave pipeline [SCENE] [--size smoke|quick|full] [--out DIR]` (issue 8): the whole
// study in one command; parses the options into a pipeline::StudyRequest and calls
// pipeline::run_study (pipeline/include/voidwave/pipeline/study.hpp says what it does).
#include <iosfwd>

#include "command.hpp"
#include "voidwave/pipeline/study.hpp"

namespace voidwave {

struct PipelineCommand {
  CLI::App* app = nullptr;
  pipeline::StudyRequest request;
};

void add_pipeline_command(CLI::App& app, PipelineCommand& command);
int run_pipeline_command(const PipelineCommand& command, std::ostream& out, std::ostream& err);

}  // namespace voidwave
