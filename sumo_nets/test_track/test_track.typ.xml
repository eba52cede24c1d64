<?xml version="1.0" encoding="UTF-8"?>
<!-- Lane type of the test track: two lanes of 3.6 m (Japanese expressway standard lane width).
     Speed limit 100 km/h (as the expressway): with the mixed demand's speedFactor bounds every class stays inside
     its drivers' checked, stable speeds (<= 130 km/h; the operating envelope is checked before a run). -->
<types>
    <type id="test_track" numLanes="2" speed="27.778" width="3.6" priority="10" spreadType="center"/>
</types>
