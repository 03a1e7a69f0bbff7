# Deliberately broken config files and the error each must give.
# file: path below this folder; error: exception class from lera_flow.errors;
# at: file name:line[:column] of the reported location (checked by hand once);
# message: fragments that must all appear in the message.
# Pipelines are loaded with this folder on the search path (so they can use
# the broken stage specs in stages/); stage specs are loaded by path.
- {file: pipelines/yaml_syntax_error.yaml, error: PipelineError, at: "yaml_syntax_error.yaml:6:7", message: ["YAML syntax error", "flow mapping that starts at line 5"]}
- {file: pipelines/tab_indentation.yaml, error: PipelineError, at: "tab_indentation.yaml:4:1", message: ["tab character in indentation"]}
- {file: pipelines/duplicate_key.yaml, error: PipelineError, at: "duplicate_key.yaml:10:7", message: ["duplicate key 'plan'", "first defined at line 7"]}
- {file: pipelines/empty_file.yaml, error: PipelineError, at: "empty_file.yaml:1:1", message: ["file is empty"]}
- {file: pipelines/top_level_list.yaml, error: PipelineError, at: "top_level_list.yaml:1:1", message: ["must be a mapping", "got list"]}
- {file: pipelines/unknown_top_key.yaml, error: PipelineError, at: "unknown_top_key.yaml:2:1", message: ["unknown key 'stagse'", "Did you mean 'stages'?"]}
- {file: pipelines/unknown_node_key.yaml, error: PipelineError, at: "unknown_node_key.yaml:4:5", message: ["unknown key 'usse' in stages.replan", "Did you mean 'uses'?"]}
- {file: pipelines/decoding_unknown_key.yaml, error: PipelineError, at: "decoding_unknown_key.yaml:5:16", message: ["unknown key 'temprature'", "Did you mean 'temperature'?"]}
- {file: pipelines/model_wrong_type.yaml, error: PipelineError, at: "model_wrong_type.yaml:5:12", message: ["stages.replan.model", "valid string", "got 42"]}
- {file: pipelines/stages_is_a_list.yaml, error: PipelineError, at: "stages_is_a_list.yaml:3:3", message: ["stages:", "valid dictionary"]}
- {file: pipelines/temperature_out_of_range.yaml, error: PipelineError, at: "temperature_out_of_range.yaml:6:20", message: ["stages.replan.decoding.temperature", "less than or equal to 2", "got 5"]}
- {file: pipelines/missing_uses.yaml, error: PipelineError, at: "missing_uses.yaml:3:3", message: ["missing required key 'uses' in stages.replan"]}
- {file: pipelines/stage_named_input.yaml, error: PipelineError, at: "stage_named_input.yaml:3:3", message: ["bad stage name 'input'"]}
- {file: pipelines/unknown_action_schema.yaml, error: PipelineError, at: "unknown_action_schema.yaml:2:16", message: ["no action schema named 'tabletpo'", "Did you mean 'tabletop'?"]}
- {file: pipelines/unknown_stage_spec.yaml, error: PipelineError, at: "unknown_stage_spec.yaml:4:11", message: ["unknown stage spec 'lok'", "Did you mean 'look'?"]}
- {file: pipelines/dangling_stage_ref.yaml, error: PipelineError, at: "dangling_stage_ref.yaml:11:20", message: ["'explian.output' refers to a stage that does not exist", "Did you mean 'explain.output'?"]}
- {file: pipelines/dangling_input_ref.yaml, error: PipelineError, at: "dangling_input_ref.yaml:6:14", message: ["unknown pipeline input 'input.imgae'", "Did you mean 'input.image'?"]}
- {file: pipelines/bad_wire_format.yaml, error: PipelineError, at: "bad_wire_format.yaml:11:20", message: ["bad wire 'explain.out'", "Did you mean 'explain.output'?"]}
- {file: pipelines/undeclared_slot.yaml, error: PipelineError, at: "undeclared_slot.yaml:12:7", message: ["has no input slot 'sceen'", "Did you mean 'scene'?"]}
- {file: pipelines/missing_required_input.yaml, error: PipelineError, at: "missing_required_input.yaml:5:5", message: ["required input 'examples'", "not wired"]}
- {file: pipelines/image_into_text_slot.yaml, error: PipelineError, at: "image_into_text_slot.yaml:8:14", message: ["'scene' is a text slot", "input.image is an image"]}
- {file: pipelines/text_into_plan_slot.yaml, error: PipelineError, at: "text_into_plan_slot.yaml:12:13", message: ["'plan' is a plan slot", "explain.output is a text"]}
- {file: pipelines/cycle.yaml, error: PipelineError, at: "cycle.yaml:12:20", message: ["cycle: explain -> replan -> explain"]}
- {file: pipelines/self_cycle.yaml, error: PipelineError, at: "self_cycle.yaml:7:13", message: ["cycle: replan -> replan"]}
- {file: pipelines/unused_stage.yaml, error: PipelineError, at: "unused_stage.yaml:3:3", message: ["stage 'look' is unused", "no stage reads look.output"]}
- {file: pipelines/output_not_a_plan.yaml, error: PipelineError, at: "output_not_a_plan.yaml:8:9", message: ["final output must be a plan", "outputs text"]}
- {file: pipelines/output_dangling.yaml, error: PipelineError, at: "output_dangling.yaml:10:9", message: ["'replna.output' refers to a stage that does not exist", "Did you mean 'replan.output'?"]}
- {file: pipelines/reasks_on_text_stage.yaml, error: PipelineError, at: "reasks_on_text_stage.yaml:5:5", message: ["'reasks' only applies to stages whose output is a plan"]}
- {file: pipelines/uses_broken_template.yaml, error: TemplateError, at: "template_missing_variable.j2:7", message: ["stage 'template_missing_variable'", "variable 'failed_action'", "not an input"]}
- {file: stages/bad_output_kind.yaml, error: StageSpecError, at: "bad_output_kind.yaml:4:9", message: ["output:", "'text' or 'plan'", "Did you mean 'plan'?"]}
- {file: stages/bad_input_kind.yaml, error: StageSpecError, at: "bad_input_kind.yaml:4:19", message: ["inputs.picture.kind", "Did you mean 'image'?"]}
- {file: stages/unknown_spec_key.yaml, error: StageSpecError, at: "unknown_spec_key.yaml:6:1", message: ["unknown key 'reask'", "Did you mean 'reasks'?"]}
- {file: stages/reasks_out_of_range.yaml, error: StageSpecError, at: "reasks_out_of_range.yaml:6:9", message: ["reasks:", "less than or equal to 10"]}
- {file: stages/missing_template_file.yaml, error: StageSpecError, at: "missing_template_file.yaml:5:11", message: ["template file 'no_such_file.j2' not found"]}
- {file: stages/template_syntax.yaml, error: TemplateError, at: "template_syntax.j2:8", message: ["stage 'template_syntax'", "syntax error", "endblock"]}
- {file: stages/template_missing_variable.yaml, error: TemplateError, at: "template_missing_variable.j2:7", message: ["template template_missing_variable.j2", "variable 'failed_action'"]}
- {file: stages/sandbox_escape.yaml, error: TemplateError, at: "sandbox_escape.j2:6", message: ["private attribute", "blocked by the sandbox"]}
- {file: stages/image_not_placed.yaml, error: TemplateError, at: "image_not_placed.j2:4", message: ["image input 'image' is never placed", "image_part(image)"]}
- {file: stages/image_in_system.yaml, error: TemplateError, at: "image_in_system.j2:3", message: ["only be placed in the user message"]}
- {file: stages/unknown_block.yaml, error: TemplateError, at: "unknown_block.j2:4", message: ["unknown block 'usr'", "Did you mean 'user'?"]}
- {file: stages/reask_template_unknown_variable.yaml, error: TemplateError, at: "reask_template_unknown_variable.yaml:6:17", message: ["variable 'eror'", "Did you mean 'error'?"]}
- {file: pipelines/billion_laughs.yaml, error: PipelineError, at: "billion_laughs.yaml:3:8", message: ["alias '*a' is not supported", "anchors and aliases"]}
- {file: pipelines/self_alias.yaml, error: PipelineError, at: "self_alias.yaml:2:13", message: ["alias '*x' is not supported"]}
- {file: pipelines/deep_flow_list.yaml, error: PipelineError, at: "deep_flow_list.yaml:2:1008", message: ["maximum nesting depth"]}
- {file: pipelines/deep_block_mapping.yaml, error: PipelineError, at: "deep_block_mapping.yaml:52:51", message: ["nesting is deeper than 50 levels"]}
- {file: stages/include_tag.yaml, error: TemplateError, at: "include_tag.j2:3", message: ["{% include %} is not supported"]}
- {file: stages/import_tag.yaml, error: TemplateError, at: "import_tag.j2:1", message: ["{% import %} is not supported"]}
- {file: stages/extends_tag.yaml, error: TemplateError, at: "extends_tag.j2:1", message: ["{% extends %} is not supported"]}
- {file: stages/filter_typo.yaml, error: TemplateError, at: "filter_typo.j2:3", message: ["unknown filter 'uper'", "Did you mean 'upper'?"]}
- {file: stages/template_escapes_dotdot.yaml, error: StageSpecError, at: "template_escapes_dotdot.yaml:5:11", message: ["points outside the spec's folder"]}
- {file: stages/template_absolute.yaml, error: StageSpecError, at: "template_absolute.yaml:5:11", message: ["points outside the spec's folder"]}
- {file: stages/reask_template_private.yaml, error: TemplateError, at: "reask_template_private.yaml:6:17", message: ["private attribute", "blocked by the sandbox"]}
- {file: stages/reask_template_include.yaml, error: TemplateError, at: "reask_template_include.yaml:6:17", message: ["{% include %} is not supported"]}
- {file: pipelines/uses_escape.yaml, error: PipelineError, at: "uses_escape.yaml:5:11", message: ["a path outside the search path"]}
