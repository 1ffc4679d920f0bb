<?xml version="1.0"?>
<robot name="r"></robot>
