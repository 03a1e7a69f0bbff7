# Tabletop pick-and-place (the LERa PyBullet tasks): blocks and bowls on a table.
# The object vocabulary (e.g. "cyan block", "red bowl") comes from each episode.
# Predicate syntax and type rules: lera_flow/action_schemas/predicates.py and
# lera_flow/action_schemas/action_schema.py.
name: tabletop
description: A robot arm moves coloured blocks onto other blocks or into bowls.
version: 1
ends_with: done

types:
  object:
    description: any block or bowl in the scene
  block:
    description: a block
    patterns: ["* block"]
  bowl:
    description: a bowl
    patterns: ["* bowl"]
  target:
    description: a block or a bowl
    includes: [block, bowl]

predicates:
  hand_empty:
    description: the gripper holds nothing
    when_false: the gripper already holds a block; place it before picking another
  holding:
    args: 1
    description: the gripper holds this block
    when_false: the gripper is empty; pick a block before placing
    when_true: "{0} is the block in the gripper; it cannot be placed on itself"
  located:
    args: 1
    description: the object's current position is known
    when_false: "{0} has not been located since it last moved; add locate({0}) before this step"
  on:
    args: 2
    description: the first object rests on top of (or inside) the second

initial_facts: [hand_empty]

actions:
  locate:
    args: {obj: object}
    aliases: [find]
    # description: the official prompts' items (in our words); plus_description: lera-flow's
    # own fuller text, shown by the *-plus pipelines
    description: >-
      Find where the block or bowl is, so that the arm can go to it to pick it
      up or to place something on it. Takes exactly one object name.
    plus_description: >-
      Find the block or bowl on the table and record its current position.
      Needed before picking a block or placing onto an object, and again after
      that object has moved.
    adds: ["located(obj)"]
  pick:
    args: {obj: block}
    aliases: [pick_up]
    description: >-
      Pick up the block. Works only when its position is known, so locate it
      first. Takes exactly one object name.
    plus_description: >-
      Grasp the located block with the empty gripper and lift it. Bowls cannot
      be picked.
    requires: ["located(obj)", "hand_empty"]
    deletes: ["hand_empty", "on(obj, *)"]
    adds: ["holding(obj)"]
  place:
    args: {target: target}
    aliases: [place_on_top_of, place_on, put_on]
    description: >-
      Put whatever the gripper holds on top of the named object; for example,
      place('blue block') puts it on the blue block. Takes exactly one object
      name.
    plus_description: >-
      Carry the block in the gripper over the located target (a block or a
      bowl) and release it on top of the target.
    requires: ["located(target)", "holding(?held)", "not holding(target)"]
    deletes: ["holding(?held)", "located(?held)"]
    adds: ["hand_empty", "on(?held, target)"]
  done:
    description: Say that the task is complete.
    plus_description: Say that the task is complete. Every plan ends with done().

# The official LERa prompts' hint and rules of thumb (in our words), and their
# list of every action with every object; the *-plus pipelines add key_facts.
# Look and Replan read failure_hints; Explain reads them with explain_hints added.
failure_hints:
  - The robot may drop an object while the gripper is moving.
explain_hints:
  - The gripper then goes on moving as if it still held the object.
rules:
  - Always locate a block before you pick it up.
  - Always locate an object before you place something on it.
  - Pick a block only when the gripper is empty and the block has been located.
  - Place only when the gripper holds a block and the target has been located.
list_calls: true

# lera-flow's own richer facts (the *-plus pipelines show them).
key_facts:
  - The robot may drop a block while carrying it; a dropped block lands on the table, away from its target.
  - A block can only be picked after it has been located, and only when the gripper is empty.
  - A block that has been moved must be located again before it is picked or used as a target.
  - Blocks can go on other blocks or into bowls; bowls themselves are never moved.
  - Blocks that already rest where the instruction wants them should be left alone.

# Example answers of the official-content Replan prompts: they show what an answer
# looks like (as the official three do: plain plans, one without a pick), not how to
# recover from a drop. The worked recovery examples below are the *-plus pipelines'.
answer_examples:
  - objects: [orange block, purple bowl]
    plan: "[locate('orange block'), pick('orange block'), locate('purple bowl'), place('purple bowl'), done()]"
  - objects: [purple block, orange block]
    plan: "[locate('purple block'), pick('purple block'), locate('orange block'), place('orange block'), done()]"
  - objects: [orange block, purple bowl]
    holding: orange block
    plan: "[locate('purple bowl'), place('purple bowl'), done()]"

examples:
  - instruction: Put the cyan block in the red bowl.
    objects: [cyan block, gray block, red bowl]
    old_plan: "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
    failure: >-
      place('red bowl') failed: the cyan block slipped out of the gripper on
      the way and now lies on the table next to the gray block.
    explanation: >-
      The gripper is empty and the cyan block moved, so it must be located and
      picked again before it can be placed in the red bowl.
    new_plan: "[locate('cyan block'), pick('cyan block'), locate('red bowl'), place('red bowl'), done()]"
  - instruction: Put every block in the bowl of the same color.
    objects: [blue block, red block, blue bowl, red bowl]
    old_plan: >-
      [locate('blue block'), pick('blue block'), locate('blue bowl'),
      place('blue bowl'), locate('red block'), pick('red block'),
      locate('red bowl'), place('red bowl'), done()]
    failure: >-
      place('red bowl') failed: the red block fell beside the red bowl. The
      blue block is already inside the blue bowl.
    explanation: >-
      Only the red block is out of place. The blue block is done and must not
      be moved again.
    new_plan: "[locate('red block'), pick('red block'), locate('red bowl'), place('red bowl'), done()]"
  - instruction: Build a tower with the yellow block on top of the green block.
    objects: [yellow block, green block, blue bowl]
    old_plan: "[locate('yellow block'), pick('yellow block'), locate('green block'), place('green block'), done()]"
    failure: >-
      place('green block') failed: the yellow block dropped half-way and
      rolled in front of the blue bowl.
    explanation: >-
      The yellow block is back on the table, so it must be located and picked
      again; the green block has not moved and stays the target.
    new_plan: "[locate('yellow block'), pick('yellow block'), locate('green block'), place('green block'), done()]"
