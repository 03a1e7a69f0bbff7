version: 1
tasks:
  - instruction: Put the apple in the fridge.
    graph:
      nodes:
        - {id: 1, class_name: kitchen, category: Rooms}
        - {id: 2, class_name: character, category: Characters}
        - {id: 10, class_name: fridge, category: Appliances, properties: [CAN_OPEN, CONTAINERS], states: [CLOSED, OPEN]}
        - {id: 12, class_name: food_apple, category: Food, properties: [GRABBABLE]}
      edges:
        - {from_id: 2, relation_type: INSIDE, to_id: 1}
        - {from_id: 10, relation_type: INSIDE, to_id: 1}
        - {from_id: 12, relation_type: INSIDE, to_id: 1}
    plan: ["[WALK] <food_apple> (12)", "[GRAB] <food_apple> (12)", "[WALK] <fridge> (10)",
           "[PUTIN] <food_apple> (12) <fridge> (10)"]
    goals: [{from_id: 12, relation_type: INSIDE, to_id: 10}]
