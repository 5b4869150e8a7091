# The three-finger hand (shorthand `model_set: fingers`): the palm welded with its centre 0.10 m
# above the object's (drake_coop.plant.fingers_world.PALM_HEIGHT; a test checks the two agree).
# Drake model directives; the object, the frictional point contact on the SAP plant and the
# start pose (the fingertips pressed in by the squeeze's normal forces) are the finger world's
# code (drake_coop.plant.fingers_world). The controllers' model is this file alone.
directives:
- add_model:
    name: three_finger_hand
    file: package://drake_coop/three_finger_hand/three_finger_hand.sdf
- add_weld:
    parent: world
    child: three_finger_hand::palm
    X_PC: {translation: [0.0, 0.0, 0.10]}
