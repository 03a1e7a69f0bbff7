# Test fixture: a VirtualHome-style schema written in the same predicate syntax.
name: virtualhome_like
description: A household character walks, grabs, opens and switches things.
types:
  room: {patterns: ["kitchen (*)", "bedroom (*)", "livingroom (*)"]}
  container: {patterns: ["microwave (*)", "fridge (*)", "cabinet (*)"]}
  switchable: {patterns: ["microwave (*)", "stove (*)", "tv (*)"]}
  grabbable: {patterns: ["salmon (*)", "apple (*)", "plate (*)"]}
predicates:
  near: {args: 1, when_false: "the character is not next to {0}; walk to it first"}
  closed: {args: 1, when_false: "{0} is already open", when_true: "{0} is closed"}
  switched_on: {args: 1, when_true: "{0} is already on"}
  holding: {args: 1, when_false: "the character does not hold {0}; grab it first"}
  free_hand: {description: a hand is free}
  inside: {args: 2}
initial_facts: [free_hand]
actions:
  walk:
    args: {place: object}
    description: Walk to a room or an object.
    deletes: ["near(*)"]
    adds: ["near(place)"]
  grab:
    args: {obj: grabbable}
    description: Pick up an object that is near.
    requires: ["near(obj)", "free_hand"]
    deletes: ["free_hand", "inside(obj, *)"]
    adds: ["holding(obj)"]
  open:
    args: {obj: container}
    description: Open a closed container.
    requires: ["near(obj)", "closed(obj)"]
    deletes: ["closed(obj)"]
  close:
    args: {obj: container}
    description: Close an open container.
    requires: ["near(obj)", "not closed(obj)"]
    adds: ["closed(obj)"]
  putin:
    args: {obj: grabbable, container: container}
    description: Put the held object into an open container.
    requires: ["holding(obj)", "near(container)", "not closed(container)"]
    deletes: ["holding(obj)"]
    adds: ["free_hand", "inside(obj, container)"]
  switchon:
    args: {obj: switchable}
    description: Switch an appliance on (a microwave must be closed).
    requires: ["near(obj)", "not switched_on(obj)"]
    adds: ["switched_on(obj)"]
key_facts:
  - Containers may start open or closed.
