<ServerManagerConfiguration>
  <ProxyGroup name="representations">
    <!-- UniformGridVolumeRepresentation (ParaView's "Volume") with
         vtkSlitLightVolumeMapper: every Volume property applies. -->
    <RepresentationProxy name="SlitLightRepresentation"
      class="vtkSlitLightRepresentation"
      processes="client|renderserver|dataserver"
      base_proxygroup="representations"
      base_proxyname="UniformGridVolumeRepresentation">
      <Documentation>
        Volume rendering of image data by the slit-light model (Li, Xie and
        Attikiouzel, ICIP 1994): the light casts real shadows inside the volume.
      </Documentation>
      <IntVectorProperty name="Shadows" label="Shadows" command="SetShadows"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>The slit light is absorbed on its way in (real shadows).
        Off, every sample receives the full light.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="SlitLightIndex" label="Shadow Light" command="SetSlitLightIndex"
        number_of_elements="1" default_values="-1">
        <IntRangeDomain name="range" min="-1" />
        <Documentation>Which switched-on light casts the shadows: its index among
        the view's lights (ParaView's light kit: 0 head, 1 key, 2 fill, 3 and 4
        back lights; lights added with AddLight come after), or -1: the first
        positional light, else the first scene light, else the first camera
        light (the key light).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Preset" label="Quality" command="SetPreset"
        number_of_elements="1" default_values="1">
        <EnumerationDomain name="enum">
          <Entry text="Fast" value="0" />
          <Entry text="Balanced" value="1" />
          <Entry text="Accurate" value="2" />
          <Entry text="Reference" value="3" />
        </EnumerationDomain>
        <Documentation>The mapper's speed-and-accuracy preset.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads" label="Threads" command="SetNumberOfThreads"
        number_of_elements="1" default_values="0">
        <IntRangeDomain name="range" min="0" max="1024" />
        <Documentation>Threads for the slice planes (0: vtkSMPTools' default).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="DensityWindow" label="Density Window" command="SetDensityWindow"
        number_of_elements="2" default_values="0 0">
        <Documentation>Scalars in [lo, hi] map to densities in [0, 1]; hi &lt;= lo
        (the default) means the data's range.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="ScatteringPoints" label="Scattering Function"
        command="AddScatteringPoint" clean_command="RemoveAllScatteringPoints"
        repeat_command="1" number_of_elements_per_command="2" number_of_elements="0">
        <Documentation>The paper's scattering function f_s as (scalar, value)
        pairs; none (the default): no explicit f_s.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="SplitMode" label="Distributed Split" command="SetSplitMode"
        number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry text="X Slabs" value="0" />
          <Entry text="Y Slabs" value="1" />
          <Entry text="Z Slabs" value="2" />
          <Entry text="Blocks" value="3" />
        </EnumerationDomain>
        <Documentation>How the data is split between ranks (MPI): slabs across
        the axis along the camera's view-up keep every light ray inside one rank's
        piece; Blocks is ParaView's default split.</Documentation>
      </IntVectorProperty>
    </RepresentationProxy>

    <Extension name="UniformGridRepresentation">
      <RepresentationType subproxy="SlitLightRepresentation" text="Slit Light" />
      <SubProxy>
        <Proxy name="SlitLightRepresentation"
          proxygroup="representations" proxyname="SlitLightRepresentation" />
        <ShareProperties subproxy="VolumeRepresentation">
          <Exception name="Input" />
          <Exception name="Visibility" />
          <Exception name="Representation" />
        </ShareProperties>
        <ExposedProperties>
          <!-- ParaView shows its "Volume Rendering" group only for the
               representation types named "Volume" and "NVIDIA IndeX": the
               Volume properties this mapper uses are shown again here, under
               names of their own (SlitLight...). Not BlendMode: ParaView 5.11
               offers Composite, Isosurface and Slice, and this mapper renders
               the first only. ShareProperties copies
               Volume's values into this subproxy (one way): setting Shade
               sets both, setting SlitLightShade sets this one only. -->
          <PropertyGroup label="Slit Light">
            <Property name="Shadows" />
            <Property name="SlitLightIndex" />
            <Property name="Preset" />
            <Property name="Shade" exposed_name="SlitLightShade" />
            <Property name="ScalarOpacityUnitDistance" exposed_name="SlitLightScalarOpacityUnitDistance" />
            <Property name="NumberOfThreads" panel_visibility="advanced" />
            <Property name="DensityWindow" panel_visibility="advanced" />
            <Property name="SplitMode" panel_visibility="advanced" />
            <Property name="ScatteringPoints" panel_visibility="advanced" />
            <Hints>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                property="Representation" value="Slit Light" />
            </Hints>
          </PropertyGroup>
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>
</ServerManagerConfiguration>
