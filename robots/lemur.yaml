# Lemur's fingers hook jugs and ledges with the apex of their tip sphere, which is the finger
# link's origin (robots/lemur.urdf): the holds of holds/lemur_wall.yaml and holds/flat.yaml are
# placed for that point, with the finger rod crossing the plane of the hold's normal. A hook
# is no flat surface under the finger, so the default contact (the support point of the
# finger's collision geometry toward the hold) is not this robot's: the offsets below keep the
# link origin. Delete this file to see the default.
end_effectors:
  - {link: fl_finger, offset: [0, 0, 0]}
  - {link: fr_finger, offset: [0, 0, 0]}
  - {link: rl_finger, offset: [0, 0, 0]}
  - {link: rr_finger, offset: [0, 0, 0]}
