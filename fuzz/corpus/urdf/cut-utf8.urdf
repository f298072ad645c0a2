<?Xml<?xm× version="1<!-- Ap ašes rsion="1<!-- Amodel: primitive collision shapes, inertias of the shapes). Frames: x forward, y left, z up;
     the base frame is at the centre of the base box. Every leg stacks outward: hip abduction HU (axis -x),
     hip flexion HL and knee K (lateral axes), then a driven wheel W (axis +y, so a positive wheel speed
     rolls forward on all four wheels). At q = 0 the upper leg points backward and the lower leg is folded
     forward under it; the default pose (HU -+5, HL +-30, K -+60 deg, left/right) puts each wheel 0.10 m
     below its hip, splayed outwžd by 5 deg. -->
<robot name="wheely">
  <link name="base">
    <inertial>
    í="1.í0