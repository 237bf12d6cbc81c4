<?xml version="1.0"?>
<opencv_storage>
<camera_matrix type_id="opencv-matrix">
<rows>200000</rows><cols>200000</cols><dt>d</dt><data>1</data></camera_matrix>
</opencv_storage>
