# The Free-Flyer's wheels sit in V holds that seat their centres (holds/chimney.yaml): the
# contact point is the wheel centre, the wheel link's origin (robots/free_flyer.urdf), not
# the rim point facing the hold that the default (the support point of the wheel's collision
# cylinder) would take.
end_effectors:
  - {link: left_wheel, offset: [0, 0, 0]}
  - {link: right_wheel, offset: [0, 0, 0]}
