# VirtualHome household scripts (VirtualHome-ChaOS on the evolving-graph simulator).
# Objects are named "class (id)", e.g. "microwave (297)"; plans may also be written
# as VirtualHome script lines, "[OPEN] <microwave> (297)". The object vocabulary
# comes from each episode (lera_flow/envs/virtualhome). The simulator checks the
# preconditions itself (being close, a free hand, open/closed, on/off, plugged),
# so this schema declares no symbolic ones.
name: virtualhome
description: A household agent walks between rooms, grabs objects, and uses containers and appliances.
version: 1

actions:
  walk:
    args: {obj: object}
    aliases: [walk_to, go_to, find, run]
    description: >-
      Walk to the object (or room) and stand next to it. Needed before grabbing,
      opening, closing, switching or putting anything into it. Walking to a
      container also brings the agent next to the objects inside it.
  grab:
    args: {obj: object}
    aliases: [pick, pick_up, take]
    description: >-
      Take the object the agent stands next to in a free hand. Fails if the
      object is inside a closed container (open that container first) or both
      hands are full.
  open:
    args: {obj: object}
    description: >-
      Open the closed container or appliance the agent stands next to (needs a
      free hand). An appliance that is switched on cannot be opened; switch it
      off first. An already open container cannot be opened again.
  close:
    args: {obj: object}
    description: Close the open container or appliance the agent stands next to.
  putin:
    args: {obj: object, container: object}
    aliases: [put_in, put_inside, place_in]
    description: Put the held object inside the open container the agent stands next to.
  putback:
    args: {obj: object, surface: object}
    aliases: [put, put_on, place, place_on]
    description: Put the held object on top of the surface the agent stands next to.
  switchon:
    args: {obj: object}
    aliases: [switch_on, turn_on]
    description: >-
      Switch on the appliance the agent stands next to. It must be closed,
      switched off and plugged in (plug it in first if it is unplugged).
  switchoff:
    args: {obj: object}
    aliases: [switch_off, turn_off]
    description: Switch off the appliance the agent stands next to.
  plugin:
    args: {obj: object}
    aliases: [plug_in]
    description: Plug in the unplugged appliance the agent stands next to (needs a free hand).
  plugout:
    args: {obj: object}
    aliases: [plug_out, unplug]
    description: Unplug the appliance the agent stands next to (needs a free hand).

key_facts:
  - Objects are named by class and id, e.g. microwave (297); use exactly the names and ids of the scene. The fridge is the freezer (289).
  - The agent must walk to an object before grabbing, opening, closing, switching or filling it.
  - An object inside a closed container (a cupboard, a bookshelf, the fridge, the microwave) cannot be grabbed until that container is opened.
  - A microwave or dishwasher that is switched on cannot be opened; switch it off first. One that is open cannot be switched on; close it first.
  - An unplugged appliance cannot be switched on; plug it in first. A container that is already open must not be opened again.
  - Heating means the food is inside the closed microwave and the microwave is switched on; washing means the dish is inside the closed dishwasher and the dishwasher is switched on.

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
  - instruction: Put the apple in the fridge.
    objects: [food_apple (1001), freezer (289), cupboard (229)]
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
