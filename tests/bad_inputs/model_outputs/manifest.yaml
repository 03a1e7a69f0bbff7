# Adversarial model outputs and what parse_plan (and validate_plan) must make of them.
# Vocabulary for every file: `objects`; schema: `schema`. A case expects either
#   plan: the exact render_plan text, and violations: validator findings "step:rule"
# or
#   error: a fragment of PlanError.reason, and step: PlanError.step (null = whole text).
# No file may be evaluated: tests/action_schemas/test_model_output_corpus.py checks that.
schema: tabletop
objects:
- cyan block
- gray block
- red bowl
cases:
  bidi_override_in_object.txt:
    note: an object name spelled backwards behind an RTL override
    error: unknown object 'kcolb nayc' in locate()
    step: 0
  confusable_cyrillic_p_in_pick.txt:
    note: Cyrillic er looks like the p of pick
    error: unknown action 'рick' (it contains non-ASCII look-alike char
    step: 1
  confusable_cyrillic_y_in_object.txt:
    note: Cyrillic u looks like the y of cyan
    error: unknown object 'cуan block'
    step: 0
  crlf_and_tabs.txt:
    note: Windows line ends, tabs after the numbers, an alias
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  deeply_nested_brackets.txt:
    note: 5000 nested brackets (a recursion bomb for recursive parsers)
    error: output nests brackets more than 64 deep
    step: null
  deeply_nested_json.txt:
    note: 3000 nested JSON objects
    error: output nests brackets more than 64 deep
    step: null
  double_pick.txt:
    note: parses; the validator flags the second pick
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''gray block''), pick(''gray block''), locate(''red bowl''),
      place(''red bowl''), done()]'
    violations:
    - 3:precondition
  emoji_and_combining_marks.txt:
    note: an emoji and a combining accent on an object name
    error: unknown object 'cyan blocḱ'
    step: 0
  empty.txt:
    note: nothing at all
    error: 'empty plan: no actions found in the output'
    step: null
  escaped_quote_runs_away.txt:
    note: an escaped closing quote swallows the rest of the line
    error: unclosed quote in an argument (locate)
    step: 0
  eval_in_argument.txt:
    note: eval(...) as an argument
    error: expected ',' or ')' after argument 1, found '(' (locate)
    step: 0
  exec_payload.txt:
    note: exec(...) of a shell command
    error: unknown action 'exec'
    step: 0
  fstring.txt:
    note: an f-string with an injected expression
    error: expected ',' or ')' after argument 1, found 'o' (locate)
    step: 0
  fullwidth_parentheses.txt:
    note: full-width parentheses are not call syntax
    error: 'empty plan: no actions found in the output'
    step: null
  html_list.txt:
    note: the plan as an HTML list
    plan: '[locate(''cyan block''), pick(''cyan block''), done()]'
    violations: []
  huge_200kb_prose_then_plan.txt:
    note: 200 kB of scene description, then the plan (must still parse quickly)
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  import_os_system.txt:
    note: 'code injection: __import__(''os'').system(...)'
    error: unknown action '__import__'
    step: 0
  json_action_is_a_number.txt:
    note: JSON with a number where the action name belongs
    error: the action name must be a string, got int (7)
    step: 0
  json_args_contain_null.txt:
    note: JSON with null as an argument
    error: 'arguments must be object names (strings), got NoneType None '
    step: 0
  json_args_is_a_number.txt:
    note: JSON with a number where the argument list belongs
    error: the arguments must be a list of names, got int (locate)
    step: 0
  json_trailing_comma.txt:
    note: invalid JSON array (trailing comma); each object is still read on its own
    plan: '[locate(''cyan block''), done()]'
    violations: []
  keyword_arg_injection.txt:
    note: code injection as a keyword argument
    error: expected ',' or ')' after argument 1, found '(' (locate)
    step: 0
  lambda_call.txt:
    note: an immediately called lambda is an entry of the list that is not an action
    error: "'(lambda:' is not an action"
    step: 0
  lambda_prefix.txt:
    note: 'a stray lambda: prefix is an entry of the list that is not an action (never dropped)'
    error: "'lambda:' is not an action"
    step: 0
  markdown_table.txt:
    note: the plan as a markdown table
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  missing_done.txt:
    note: no final done()
    error: the plan must end with done()
    step: 4
  missing_locate.txt:
    note: parses; the validator flags pick before locate
    plan: '[pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations:
    - 0:precondition
  nested_fences.txt:
    note: a python fence inside a four-backtick markdown fence
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  nul_bytes.txt:
    note: a NUL byte inside an object name
    error: output contains the control character U+0000 at offset 13
    step: null
  old_and_new_plan.txt:
    note: 'the old plan echoed before the new one: the last plan wins'
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  pick_a_bowl.txt:
    note: parses; the validator flags a bowl as pick's argument
    plan: '[locate(''red bowl''), pick(''red bowl''), done()]'
    violations:
    - 1:domain
  pick_of_import.txt:
    note: code injection inside an argument
    error: expected ',' or ')' after argument 1, found '(' (pick)
    step: 1
  place_with_empty_gripper.txt:
    note: parses; the validator flags place with nothing held
    plan: '[locate(''red bowl''), place(''red bowl''), done()]'
    violations:
    - 1:precondition
  place_with_two_arguments.txt:
    note: 'pick-and-place style place(object, target): wrong arity'
    error: 'place takes 1 argument(s) place(target: target), got 2'
    step: 2
  prose_only.txt:
    note: a refusal without any action
    error: 'empty plan: no actions found in the output'
    step: null
  python_dict_repr.txt:
    note: Python dict repr (single quotes) read without eval
    plan: '[pick(''cyan block''), done()]'
    violations:
    - 0:precondition
  rtl_marks_around_plan.txt:
    note: right-to-left override and marks around a good plan (format characters are dropped)
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  script_style_in_tabletop.txt:
    note: VirtualHome script style for tabletop actions
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  too_long_260kb.txt:
    note: 'over the input cap: rejected before any scanning'
    error: output too long (260001 characters
    step: null
  too_many_items.txt:
    note: '2500 action items: scanning stops early'
    error: output has more than 2000 action-like items
    step: null
  unclosed_call.txt:
    note: the output stops in the middle of a call
    error: unclosed '(' in a call (pick)
    step: 1
  unclosed_fence.txt:
    note: a JSON fence that is never closed
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  unknown_action_grasp.txt:
    note: an action the schema does not have
    error: unknown action 'grasp'
    step: 1
  whitespace_only.txt:
    note: spaces, tabs and newlines only
    error: 'empty plan: no actions found in the output'
    step: null
  wrong_object_name.txt:
    note: an object that is not in the scene
    error: unknown object 'blue block'
    step: 0
  zero_width_in_action_names.txt:
    note: zero-width joiners/spaces and a BOM inside action names
    plan: '[locate(''cyan block''), pick(''cyan block''), locate(''red bowl''), place(''red bowl''), done()]'
    violations: []
  prose_steps_then_a_line_of_actions.txt:
    note: steps written as sentences, then a last line of actions; the sentences are not dropped
    error: 'line 1 of the answer was not read: "Step one: locate(''cyan block'')'
    step: null
  assert_else_program.txt:
    note: a ProgPrompt-style program that branches with assert/else; never read as its last fragment
    error: 'line 4 of the answer is a conditional'
    step: null
  two_lists_after_an_old_plan.txt:
    note: the old plan may be left out, but the new plan split in two by a heading may not
    error: 'line 5 of the answer was not read: "1. locate(''cyan block'')"'
    step: null
