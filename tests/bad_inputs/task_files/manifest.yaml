# Deliberately broken VirtualHome task files (--env-opt dataset=FILE) and the error each must give.
# file: name in this folder; at: file name:line:column of the reported location (checked by hand
# once); message: fragments that must all appear. Every one is a TaskFileError, refused in well
# under a second (the alias bombs too: their expansion is counted, never built).
- {file: yaml_syntax_error.yaml, at: "yaml_syntax_error.yaml:5:5", message: ["YAML syntax error", "flow sequence that starts at line 4"]}
- {file: empty_file.yaml, at: "empty_file.yaml:1:1", message: ["file is empty"]}
- {file: tab_indentation.yaml, at: "tab_indentation.yaml:4:1", message: ["tab character in indentation"]}
- {file: duplicate_key.yaml, at: "duplicate_key.yaml:6:5", message: ["duplicate key 'plan'", "first defined at line 4"]}
- {file: merge_key.yaml, at: "merge_key.yaml:5:5", message: ["merge keys ('<<') are not supported"]}
- {file: deep_nesting.yaml, at: "deep_nesting.yaml:2:107", message: ["nesting is deeper than 100 levels"]}
- {file: self_alias.yaml, at: "self_alias.yaml:2:8", message: ["an alias refers to a value that contains it"]}
- {file: alias_bomb.yaml, at: "alias_bomb.yaml:8:4", message: ["expands to more than 5,000,000 values"]}
- {file: alias_bomb_mapping.yaml, at: "alias_bomb_mapping.yaml:9:5", message: ["expands to more than 5,000,000 values"]}
- {file: duplicate_tasks.json, at: "duplicate_tasks.json:4:3", message: ["duplicate key 'tasks'", "first defined at line 3"]}
- {file: duplicate_key_tab_indented.json, at: "duplicate_key_tab_indented.json:6:4", message: ["duplicate key 'instruction'", "first defined at line 4"]}
- {file: open_and_closed.yaml, at: "open_and_closed.yaml:8:115", message: ["node 10 (fridge) is both CLOSED and OPEN"]}
