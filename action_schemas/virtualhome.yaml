# VirtualHome household scripts on the evolving-graph simulator (eai-eval 1.0.5).
# Every action the simulator executes (its Action enum, minus LOOKAT_SHORT and
# LOOKAT_LONG, which it has no executor for), with the arity it demands and its
# checks and effects written in the predicate language of
# lera_flow/action_schemas/predicates.py. The simulator stays the authority on what
# happens; these literals are what a symbolic check can see:
# lera_flow.envs.virtualhome.facts turns a scene graph into the facts they
# range over, and tests/envs/virtualhome/test_schema_semantics.py checks that
# no shipped program the simulator executes is rejected.
# Objects are named "class (id)", e.g. "microwave (297)"; plans may be written
# as VirtualHome script lines, "[OPEN] <microwave> (297)" or "(1.297)".
name: virtualhome
description: A household agent walks between rooms and uses the objects, containers and appliances of a VirtualHome scene.
version: 2

predicates:
  # the agent
  close: {args: 1, description: "the agent stands next to it (a CLOSE edge from the character)"}
  facing: {args: 1, description: the agent faces it}
  holding: {args: 1, when_false: "the agent does not hold {0}; grab it first"}
  in_hand: {args: 2, description: "which hand holds it ('left' or 'right')"}
  hand_free: {args: 1, description: "the hand ('left' or 'right') holds nothing"}
  sitting: {when_true: "the agent is sitting; stand up first"}
  lying: {when_true: "the agent is lying; stand up first"}
  agent_in: {args: 1, description: the room the agent is in}
  agent_on: {args: 1, description: what the agent sits or lies on}
  wearing: {args: 1, when_false: "the agent does not wear {0}"}
  # relations between objects
  "on": {args: 2, description: "{0} rests on {1}"}
  inside: {args: 2, description: "{0} is inside the object {1} (rooms: in_room)"}
  near: {args: 2, description: "{0} is close to {1} (a CLOSE edge between objects)"}
  faces: {args: 2, description: "{0} faces {1}"}
  in_room: {args: 2, description: "{0} is in room {1} (a room is in itself)"}
  came_from: {args: 2, description: "where the held object {0} was grabbed from"}
  # object states
  open: {args: 1, when_false: "{0} is not open"}
  closed: {args: 1, when_false: "{0} is not closed"}
  switched_on: {args: 1, when_false: "{0} is not switched on", when_true: "{0} is switched on; switch it off first"}
  switched_off: {args: 1, when_false: "{0} is not switched off"}
  plugged_in: {args: 1, when_false: "{0} is not plugged in"}
  plugged_out: {args: 1, when_false: "{0} is not unplugged", when_true: "{0} is unplugged; plug it in first"}
  clean: {args: 1}
  dirty: {args: 1}
  # what an object is (never changes)
  has: {args: 2, when_false: "{0} does not have the property {1}"}
  is_a: {args: 2, description: "{0} is of class {1} ('knife' also for any class containing knife)"}
  # derived
  reachable:
    args: 1
    params: [x]
    holds_if:
      - close(x)
      - close(?y), near(?y, x)
      - close(?y), on(x, ?y)
    when_false: "the agent is not close to {0}; walk to it first"
  facing_to:
    args: 1
    params: [x]
    holds_if:
      - facing(x)
      - facing(?y), faces(?y, x)
    when_false: "the agent does not face {0}; turn to it first"
  enclosed:
    args: 1
    params: [x]
    holds_if: ["inside(x, ?c), closed(?c)"]
    when_true: "{0} is inside a closed container; open it first"
  seated:
    holds_if: [sitting, lying]
    when_false: "the agent is neither sitting nor lying"
  findable:
    args: 1
    params: [x]
    holds_if:
      - wearing(x)
      - has(x, 'BODY_PART')
      - reachable(x)
      - not sitting, not lying, in_room(x, ?r)
    when_false: "{0} cannot be reached: the agent is sitting or lying, or {0} is in no room"
  graspable:
    args: 1
    params: [x]
    holds_if: ["has(x, 'GRABBABLE')", "is_a(x, 'water')", "is_a(x, 'child')"]
    when_false: "{0} cannot be grabbed"
  openable:
    args: 1
    params: [x]
    holds_if: ["has(x, 'CAN_OPEN')", "is_a(x, 'desk')", "is_a(x, 'window')"]
    when_false: "{0} cannot be opened"
  takes_inside:
    args: 1
    params: [x]
    holds_if: ["not has(x, 'CAN_OPEN')", open(x)]
    when_false: "{0} is closed; open it first"
  open_appliance:
    args: 1
    params: [x]
    holds_if: ["has(x, 'CAN_OPEN'), open(x)"]
    when_true: "{0} is open; close it before switching it on"
  hand_available:
    holds_if: ["hand_free(?h)"]
    when_false: "both hands are full; put something down first"
  holding_something:
    holds_if: ["holding(?o)"]
    when_false: "the agent holds nothing"
  drinkable:
    args: 1
    params: [x]
    holds_if: ["has(x, 'DRINKABLE')", "has(x, 'RECIPIENT')"]
    when_false: "{0} is neither drinkable nor a recipient"
  pourable:
    args: 1
    params: [x]
    holds_if: ["has(x, 'POURABLE')", "has(x, 'DRINKABLE')"]
    when_false: "{0} cannot be poured"
  receives:
    args: 1
    params: [x]
    holds_if: ["has(x, 'RECIPIENT')", "is_a(x, 'hands_both')", "is_a(x, 'sponge')", "is_a(x, 'face')"]
    when_false: "{0} cannot receive what is poured"
  typeable:
    args: 1
    params: [x]
    holds_if: ["is_a(x, 'keyboard')", "has(x, 'HAS_SWITCH')"]
    when_false: "{0} has no keys or switch to type on"
  same_room:
    args: 1
    params: [x]
    holds_if: ["in_room(x, ?r), agent_in(?r)"]
    when_false: "{0} is in another room"
  watch_posture:
    args: 1
    params: [x]
    holds_if: ["is_a(x, 'computer')", "not sitting, not lying", facing(x)]
    when_false: "the agent sits or lies without facing {0}"
  movable:
    args: 1
    params: [x]
    holds_if: ["has(x, 'MOVABLE')", "is_a(x, 'button')", "is_a(x, 'chair')", "is_a(x, 'curtain')"]
    when_false: "{0} cannot be moved"
  squeezable:
    args: 1
    params: [x]
    holds_if:
      - has(x, 'CLOTHES')
      - is_a(x, 'cleaning_solution')
      - is_a(x, 'tooth_paste')
      - is_a(x, 'shampoo')
      - is_a(x, 'food_peanut_butter')
      - is_a(x, 'dish_soap')
      - is_a(x, 'soap')
      - is_a(x, 'towel')
      - is_a(x, 'rag')
      - is_a(x, 'paper')
      - is_a(x, 'sponge')
      - is_a(x, 'food_lemon')
      - is_a(x, 'check')
    when_false: "{0} cannot be squeezed"
  holding_knife:
    holds_if: ["holding(?k), is_a(?k, 'knife')"]
    when_false: "the agent holds no knife"
  edible:
    args: 1
    params: [x]
    holds_if: ["has(x, 'EATABLE')", "on(?f, x), has(?f, 'EATABLE')"]
    when_false: "neither {0} nor anything on it is eatable"

actions:
  walk:
    args: {obj: object}
    aliases: [walk_to, walk_towards, go_to]
    description: >-
      Walk to the object (or room) and stand next to it, in its room. Needed before
      most actions on an object. Next to a container that opens, the agent is also
      next to what is inside it; next to an object, also next to what it stands on.
    requires: [not sitting, not lying, "in_room(obj, ?room)"]
    deletes: ["close(*)", "facing(*)", "agent_in(*)", "in_room(?h, *) for holding(?h)"]
    adds:
      - agent_in(?room)
      - close(obj)
      - close(?c) for inside(obj, ?c)
      - close(?b) for has(?b, 'BODY_PART')
      - close(?h) for holding(?h)
      - in_room(?h, ?room) for holding(?h)
      - close(?x) for inside(?x, obj), has(obj, 'CAN_OPEN')
      - close(?s) for on(obj, ?s)
  run:
    args: {obj: object}
    description: Run to the object or room; the same as walk.
    requires: [not sitting, not lying, "in_room(obj, ?room)"]
    deletes: ["close(*)", "facing(*)", "agent_in(*)", "in_room(?h, *) for holding(?h)"]
    adds:
      - agent_in(?room)
      - close(obj)
      - close(?c) for inside(obj, ?c)
      - close(?b) for has(?b, 'BODY_PART')
      - close(?h) for holding(?h)
      - in_room(?h, ?room) for holding(?h)
      - close(?x) for inside(?x, obj), has(obj, 'CAN_OPEN')
      - close(?s) for on(obj, ?s)
  find:
    args: {obj: object}
    aliases: [look_for]
    description: >-
      Find the object and get next to it: if the agent is not already next to it, it
      walks there first (which fails while sitting or lying). Unlike walk, finding
      something already within reach keeps the agent where it is.
    requires: [findable(obj)]
    deletes: ["facing(*)"]
    adds:
      - close(obj)
      - agent_in(?room) for in_room(obj, ?room), not reachable(obj)
      - close(?c) for inside(obj, ?c)
      - close(?x) for inside(?x, obj), has(obj, 'CAN_OPEN')
      - close(?s) for on(obj, ?s)
      - close(?b) for has(?b, 'BODY_PART')
  sit:
    args: {obj: object}
    aliases: [sit_down]
    description: Sit on the sittable object (chair, sofa, bed, toilet) the agent stands next to.
    requires: [reachable(obj), not sitting, "has(obj, 'SITTABLE')"]
    deletes: [lying]
    adds: [sitting, agent_on(obj), "facing(?f) for faces(obj, ?f)"]
  standup:
    aliases: [stand_up]
    description: Stand up after sitting or lying.
    requires: [seated]
    deletes: [sitting, lying]
  grab:
    args: {obj: object}
    aliases: [pick, pick_up, take]
    description: >-
      Take the object the agent stands next to in a free hand. Fails if it is inside a
      closed container (open that first), if it is already held, or if both hands are
      full.
    requires: [graspable(obj), not holding(obj), reachable(obj), not enclosed(obj), "hand_free(?hand)", "agent_in(?room)"]
    deletes: ["hand_free(?hand)", "on(obj, *)", "inside(obj, *)", "near(obj, *)", "near(*, obj)", "in_room(obj, *)", "came_from(obj, *)"]
    adds:
      - holding(obj)
      - in_hand(obj, ?hand)
      - close(obj)
      - in_room(obj, ?room)
      - close(?s) for on(obj, ?s)
      - close(?c) for inside(obj, ?c)
      - close(?n) for near(obj, ?n)
      - came_from(obj, ?s) for on(obj, ?s)
      - came_from(obj, ?c) for inside(obj, ?c)
  open:
    args: {obj: object}
    description: >-
      Open the closed container or appliance the agent stands next to (needs a free
      hand). One that is switched on cannot be opened; switch it off first.
    requires: [openable(obj), reachable(obj), hand_available, closed(obj), not switched_on(obj)]
    deletes: [closed(obj)]
    adds: [open(obj)]
  close:
    args: {obj: object}
    description: Close the open container or appliance the agent stands next to.
    requires: [openable(obj), reachable(obj), open(obj)]
    deletes: [open(obj)]
    adds: [closed(obj)]
  putback:
    args: {obj: object, surface: object}
    aliases: [put, place, place_on, put_on_top_of]
    description: Put the held object on top of the surface the agent stands next to.
    requires: [holding(obj), "in_hand(obj, ?hand)", reachable(surface)]
    deletes: [holding(obj), "in_hand(obj, *)", "came_from(obj, *)"]
    adds: ["hand_free(?hand)", "on(obj, surface)", "near(obj, surface)", "near(surface, obj)", close(surface)]
  putin:
    args: {obj: object, container: object}
    aliases: [put_in, put_inside, place_in, put_into]
    description: Put the held object inside the container the agent stands next to; a container that opens must be open.
    requires: [holding(obj), "in_hand(obj, ?hand)", reachable(container), takes_inside(container)]
    deletes: [holding(obj), "in_hand(obj, *)", "came_from(obj, *)"]
    adds: ["hand_free(?hand)", "inside(obj, container)", "near(obj, container)", "near(container, obj)", close(container)]
  putobjback:
    args: {obj: object}
    aliases: [put_back]
    description: Put the held object back where it was grabbed from (the agent must be next to that place).
    requires: [holding(obj), "in_hand(obj, ?hand)"]
    deletes: [holding(obj), "in_hand(obj, *)", "came_from(obj, *)"]
    adds: ["hand_free(?hand)", "on(obj, ?s) for came_from(obj, ?s)"]
  switchon:
    args: {obj: object}
    aliases: [switch_on, turn_on]
    description: >-
      Switch on the appliance the agent stands next to. It must be switched off,
      plugged in (plug it in first if it is unplugged) and, if it opens, closed.
    requires: ["has(obj, 'HAS_SWITCH')", reachable(obj), switched_off(obj), not plugged_out(obj), not open_appliance(obj)]
    deletes: [switched_off(obj)]
    adds: [switched_on(obj)]
  switchoff:
    args: {obj: object}
    aliases: [switch_off, turn_off]
    description: Switch off the switched-on appliance the agent stands next to.
    requires: ["has(obj, 'HAS_SWITCH')", reachable(obj), switched_on(obj)]
    deletes: [switched_on(obj)]
    adds: [switched_off(obj)]
  drink:
    args: {obj: object}
    description: Drink from the held cup, glass or drink.
    requires: [drinkable(obj), holding(obj)]
  lookat:
    args: {obj: object}
    aliases: [look_at, lookat_medium]
    description: Look at the object the agent faces (turn to it first).
    requires: [facing_to(obj)]
  pointat:
    args: {obj: object}
    aliases: [point_at]
    description: Point at the object the agent faces (turn to it first).
    requires: [facing_to(obj)]
  turnto:
    args: {obj: object}
    aliases: [turn_to]
    description: Turn to face the object.
    deletes: ["facing(*)"]
    adds: [facing(obj)]
  wipe:
    args: {obj: object}
    description: Wipe the object the agent stands next to with something held (a towel, a rag); it becomes clean.
    requires: [reachable(obj), holding_something]
    deletes: [dirty(obj)]
    adds: [clean(obj)]
  puton:
    args: {obj: object}
    aliases: [wear]
    description: Put on the held piece of clothing.
    requires: [holding(obj), "in_hand(obj, ?hand)", "has(obj, 'CLOTHES')"]
    deletes: [holding(obj), "in_hand(obj, *)"]
    adds: ["hand_free(?hand)", wearing(obj)]
  putoff:
    args: {obj: object}
    aliases: [take_off]
    description: Take off the worn piece of clothing.
    requires: [wearing(obj), "has(obj, 'CLOTHES')"]
    deletes: [wearing(obj)]
  greet:
    args: {obj: object}
    description: Greet a person.
    requires: ["has(obj, 'PERSON')"]
  drop:
    args: {obj: object}
    description: Drop the held object where the agent is.
    requires: [holding(obj), "in_hand(obj, ?hand)", "agent_in(?room)"]
    deletes: [holding(obj), "in_hand(obj, *)", "in_room(obj, *)", "came_from(obj, *)"]
    adds: ["hand_free(?hand)", "in_room(obj, ?room)"]
  release:
    args: {obj: object}
    description: Release the held object; the same as drop.
    requires: [holding(obj), "in_hand(obj, ?hand)", "agent_in(?room)"]
    deletes: [holding(obj), "in_hand(obj, *)", "in_room(obj, *)", "came_from(obj, *)"]
    adds: ["hand_free(?hand)", "in_room(obj, ?room)"]
  read:
    args: {obj: object}
    description: Read the held book, newspaper or other readable object.
    requires: ["has(obj, 'READABLE')", holding(obj)]
  touch:
    args: {obj: object}
    description: Touch the object the agent stands next to (not one shut in a closed container).
    requires: [reachable(obj), not enclosed(obj)]
  lie:
    args: {obj: object}
    aliases: [lie_down]
    description: Lie on the object (a bed, a sofa) the agent stands next to.
    requires: [reachable(obj), not lying, "has(obj, 'LIEABLE')"]
    deletes: [sitting]
    adds: [lying, agent_on(obj)]
  pour:
    args: {obj: object, target: object}
    description: Pour the held drink or liquid into the recipient the agent stands next to.
    requires: [pourable(obj), receives(target), holding(obj), reachable(target)]
    deletes: ["holding(obj) for is_a(obj, 'water')", "in_hand(obj, *) for is_a(obj, 'water')"]
    adds: ["inside(obj, target)", "hand_free(?h) for is_a(obj, 'water'), in_hand(obj, ?h)"]
  type:
    args: {obj: object}
    description: Type on the keyboard (or a device with a switch) the agent stands next to.
    requires: [reachable(obj), typeable(obj)]
  watch:
    args: {obj: object}
    description: >-
      Watch the object (a television, a screen) the agent faces in the same room;
      sitting or lying, the agent must face it directly (a computer excepted).
    requires: ["has(obj, 'LOOKABLE')", same_room(obj), facing_to(obj), watch_posture(obj), not enclosed(obj)]
  push:
    args: {obj: object}
    description: Push the object the agent stands next to (needs a free hand).
    requires: [reachable(obj), not enclosed(obj), hand_available]
  pull:
    args: {obj: object}
    description: Pull the movable object the agent stands next to (needs a free hand).
    requires: [movable(obj), reachable(obj), not enclosed(obj), hand_available]
  move:
    args: {obj: object}
    description: Move the movable object the agent stands next to (needs a free hand).
    requires: [movable(obj), reachable(obj), not enclosed(obj), hand_available]
  wash:
    args: {obj: object}
    description: Wash the object the agent stands next to; it becomes clean.
    requires: [reachable(obj)]
    deletes: [dirty(obj)]
    adds: [clean(obj)]
  rinse:
    args: {obj: object}
    description: Rinse the object the agent stands next to; it becomes clean.
    requires: [reachable(obj)]
    deletes: [dirty(obj)]
    adds: [clean(obj)]
  scrub:
    args: {obj: object}
    description: Scrub the object the agent stands next to; it becomes clean.
    requires: [reachable(obj)]
    deletes: [dirty(obj)]
    adds: [clean(obj)]
  squeeze:
    args: {obj: object}
    description: Squeeze the cloth, sponge, tube or bottle the agent stands next to (needs a free hand).
    requires: [hand_available, reachable(obj), squeezable(obj)]
  plugin:
    args: {obj: object}
    aliases: [plug_in]
    description: Plug in the unplugged appliance the agent stands next to (needs a free hand).
    requires: ["has(obj, 'HAS_PLUG')", reachable(obj), hand_available, plugged_out(obj)]
    deletes: [plugged_out(obj)]
    adds: [plugged_in(obj)]
  plugout:
    args: {obj: object}
    aliases: [plug_out, unplug]
    description: Unplug the plugged-in appliance the agent stands next to (needs a free hand).
    requires: ["has(obj, 'HAS_PLUG')", reachable(obj), hand_available, plugged_in(obj)]
    deletes: [plugged_in(obj)]
    adds: [plugged_out(obj)]
  cut:
    args: {obj: object}
    description: Cut the food the agent stands next to, holding a knife in one hand with the other free.
    requires: [hand_available, reachable(obj), "has(obj, 'EATABLE')", "has(obj, 'CUTTABLE')", holding_knife]
  eat:
    args: {obj: object}
    description: Eat the food (or from the plate) the agent stands next to.
    requires: [reachable(obj), edible(obj)]
  sleep:
    description: Sleep, sitting or lying.
    requires: [seated]
  wakeup:
    aliases: [wake_up]
    description: Wake up, sitting or lying.
    requires: [seated]

key_facts:
  - Objects are named by class and id, e.g. microwave (297); use exactly the names and ids of the scene. The fridge is the freezer (289).
  - The agent must be next to an object (walk or find it) before grabbing, opening, closing, switching, touching or putting anything into or onto it.
  - An object inside a closed container (a cupboard, a bookshelf, the fridge, the microwave) cannot be grabbed or touched until that container is opened.
  - A microwave or dishwasher that is switched on cannot be opened; switch it off first. One that is open cannot be switched on; close it first.
  - An unplugged appliance cannot be switched on; plug it in first. Opening, plugging and pushing need a free hand.
  - Looking at, pointing at and watching need the agent to face the object (turn to it); a sitting or lying agent must stand up before walking.

examples:
  - instruction: Heat the salmon in the microwave.
    objects: [food_salmon (1001), microwave (297), kitchen_counter (230)]
    old_plan: >-
      [WALK] <food_salmon> (1001), [GRAB] <food_salmon> (1001), [WALK] <microwave> (297),
      [OPEN] <microwave> (297), [PUTIN] <food_salmon> (1001) <microwave> (297),
      [CLOSE] <microwave> (297), [SWITCHON] <microwave> (297)
    failure: >-
      open('microwave (297)') failed: the microwave is still switched on. The
      agent stands next to it, holding the salmon.
    explanation: >-
      The salmon is already in the agent's hand and the agent is at the
      microwave, so it only has to switch the microwave off before opening it,
      then put the salmon in, close it and switch it on again.
    new_plan: >-
      [switchoff('microwave (297)'), open('microwave (297)'),
      putin('food_salmon (1001)', 'microwave (297)'), close('microwave (297)'),
      switchon('microwave (297)')]
    facts:
      - close('microwave (297)')
      - holding('food_salmon (1001)')
      - in_hand('food_salmon (1001)', 'right')
      - hand_free('left')
      - has('microwave (297)', 'CAN_OPEN')
      - has('microwave (297)', 'HAS_SWITCH')
      - closed('microwave (297)')
      - switched_on('microwave (297)')
      - plugged_in('microwave (297)')
  - instruction: Wash the plate in the dishwasher.
    objects: [plate (1001), dishwasher (431), table (226)]
    old_plan: >-
      [WALK] <plate> (1001), [GRAB] <plate> (1001), [WALK] <dishwasher> (431),
      [OPEN] <dishwasher> (431), [PUTIN] <plate> (1001) <dishwasher> (431),
      [CLOSE] <dishwasher> (431), [SWITCHON] <dishwasher> (431)
    failure: >-
      switchon('dishwasher (431)') failed: the dishwasher is unplugged. The
      plate is inside the closed dishwasher.
    explanation: >-
      Everything but the last step worked. The dishwasher must be plugged in
      before it can be switched on.
    new_plan: "[plugin('dishwasher (431)'), switchon('dishwasher (431)')]"
    facts:
      - close('dishwasher (431)')
      - hand_free('left')
      - hand_free('right')
      - has('dishwasher (431)', 'CAN_OPEN')
      - has('dishwasher (431)', 'HAS_SWITCH')
      - has('dishwasher (431)', 'HAS_PLUG')
      - closed('dishwasher (431)')
      - switched_off('dishwasher (431)')
      - plugged_out('dishwasher (431)')
      - inside('plate (1001)', 'dishwasher (431)')
  - instruction: Put the apple in the fridge.
    objects: [food_apple (1001), freezer (289), cupboard (229), dining_room (201)]
    old_plan: >-
      [WALK] <food_apple> (1001), [GRAB] <food_apple> (1001), [WALK] <freezer> (289),
      [OPEN] <freezer> (289), [PUTIN] <food_apple> (1001) <freezer> (289),
      [CLOSE] <freezer> (289)
    failure: >-
      grab('food_apple (1001)') failed: the apple is inside the closed cupboard
      (229).
    explanation: >-
      The apple is shut in the cupboard, so the agent walks to the cupboard and
      opens it, then grabs the apple and carries on with the original plan.
    new_plan: >-
      [walk('cupboard (229)'), open('cupboard (229)'), grab('food_apple (1001)'),
      walk('freezer (289)'), open('freezer (289)'),
      putin('food_apple (1001)', 'freezer (289)'), close('freezer (289)')]
    facts:
      - hand_free('left')
      - hand_free('right')
      - agent_in('dining_room (201)')
      - in_room('cupboard (229)', 'dining_room (201)')
      - in_room('freezer (289)', 'dining_room (201)')
      - in_room('food_apple (1001)', 'dining_room (201)')
      - inside('food_apple (1001)', 'cupboard (229)')
      - has('cupboard (229)', 'CAN_OPEN')
      - has('freezer (289)', 'CAN_OPEN')
      - has('food_apple (1001)', 'GRABBABLE')
      - closed('cupboard (229)')
      - closed('freezer (289)')
