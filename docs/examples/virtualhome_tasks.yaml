# Two tasks of your own for `lera-flow run --env virtualhome --env-opt dataset=docs/examples/virtualhome_tasks.yaml`.
# The graph is VirtualHome's format (extra fields such as prefab_name or bounding_box are allowed);
# a real scene is usually given as `graph_file: my_scene.json` instead.
version: 1
tasks:
  - id: 1
    family: fridge
    instruction: Put the apple in the fridge.
    graph: &kitchen
      nodes:
        - {id: 1, class_name: kitchen, category: Rooms, properties: [], states: [], prefab_name: null, bounding_box: null}
        - {id: 2, class_name: character, category: Characters, properties: [], states: []}
        - {id: 10, class_name: fridge, category: Appliances, properties: [CAN_OPEN, CONTAINERS, HAS_PLUG], states: [CLOSED, PLUGGED_IN]}
        - {id: 11, class_name: kitchentable, category: Furniture, properties: [SURFACES], states: []}
        - {id: 12, class_name: food_apple, category: Food, properties: [GRABBABLE, EATABLE], states: []}
        - {id: 13, class_name: microwave, category: Appliances, properties: [CAN_OPEN, CONTAINERS, HAS_SWITCH, HAS_PLUG], states: [CLOSED, OFF, PLUGGED_IN]}
      edges:
        - {from_id: 2, relation_type: INSIDE, to_id: 1}
        - {from_id: 10, relation_type: INSIDE, to_id: 1}
        - {from_id: 11, relation_type: INSIDE, to_id: 1}
        - {from_id: 13, relation_type: INSIDE, to_id: 1}
        - {from_id: 12, relation_type: INSIDE, to_id: 1}
        - {from_id: 12, relation_type: "ON", to_id: 11}
        - {from_id: 12, relation_type: CLOSE, to_id: 11}
        - {from_id: 11, relation_type: CLOSE, to_id: 12}
    plan:
      - "[WALK] <food_apple> (12)"
      - "[GRAB] <food_apple> (12)"
      - "[WALK] <fridge> (10)"
      - "[OPEN] <fridge> (10)"
      - "[PUTIN] <food_apple> (12) <fridge> (10)"
      - "[CLOSE] <fridge> (10)"
    goals:
      - {from_id: 12, relation_type: INSIDE, to_id: 10}
      - {id: 10, state: CLOSED}
  - id: 2
    family: heat
    instruction: Heat the apple in the microwave.
    graph: *kitchen
    plan: |
      [WALK] <food_apple> (1.12)
      [GRAB] <food_apple> (1.12)
      [WALK] <microwave> (1.13)
      [OPEN] <microwave> (1.13)
      [PUTIN] <food_apple> (1.12) <microwave> (1.13)
      [CLOSE] <microwave> (1.13)
      [SWITCHON] <microwave> (1.13)
    goals:
      - {from_id: 12, relation_type: INSIDE, to_id: 13}
      - {id: 13, class_name: microwave, state: "ON"}
      - {action: SWITCHON}
