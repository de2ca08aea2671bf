# Endoscope camera (src/render, render::FromConfig). Lengths in mm, colours linear RGB in [0, 1].
fov_deg: 90.5            # deg, full field of view across the image width; the authors' Unity scene
near_mm: 0.4             # mm, near clip plane; the lens lies 0.5 mm behind the nose, so a wall pressed on the dome (>= 0.47 mm away in the view) is never clipped (ours)
far_mm: 300.0            # mm, far clip plane: farther wall is not drawn; lit at (25/300)^2 of full strength it shows black anyway (ours)
light_ref_mm: 25.0       # mm, distance at which a wall facing the tip is lit at full strength (inverse square beyond); ~ the colon radius
light_gain: 1.0          # -, exposure multiplier on the light (auto_light_level dims it further)
ambient: 0.01            # -, inter-reflected light relative to the tip light (also falls off), keeps grazing walls faintly visible
specular: 0.50           # -, strength of the wet-mucosa highlight (co-located light and lens)
display_curve: 0.2       # -, output curve: 0 linear (far lumen very dark), 1 gamma 2 (sqrt, flatter); ours: 0.2 detects 47/50 centreline views of C0, C2 (0.5: 44)
highlight_knee: 0.7      # -, linear level above which brightness is compressed softly instead of clipped
shininess: 60.0          # -, highlight sharpness (Schlick's approximation of a Blinn-Phong exponent)
mucosa_r: 0.85           # -, mucosa albedo red; pink-red as in Kvasir frames (the authors' texture source)
mucosa_g: 0.25           # -, mucosa albedo green
mucosa_b: 0.17           # -, mucosa albedo blue
vessel_r: 0.50           # -, submucosal vessel albedo red (darker, redder than the mucosa)
vessel_g: 0.05           # -, vessel albedo green
vessel_b: 0.06           # -, vessel albedo blue
vessel_scale_mm: 9.0     # mm, typical spacing of the larger vessels in the procedural texture
vessel_width: 0.06       # -, vessel line width in noise units (~fraction of the spacing)
vessel_strength: 0.6     # -, 0 = no vessels, 1 = full vessel colour on the lines
mottle_strength: 0.25    # -, low-frequency brightness variation of the mucosa
vignette_start: 0.75     # -, radius (fraction of half the image width) where the darkening begins
vignette_end: 1.45       # -, radius where it is full (image corners are at 1.41)
vignette_strength: 0.85  # -, darkening at vignette_end; the detector's circular crop removes it
sensor_gain: 1.0         # -, output levels x this, clipped at 255: the sensor's exposure (ours; 1 = none)
blur_deg: 0.0            # deg, Gaussian blur sigma in degrees of view: defocus and motion blur (ours; 0 = sharp, as the authors' Unity camera)
noise_levels: 0.0        # 8-bit levels, std of Gaussian pixel noise (ours; 0 = none, as the authors' Unity camera)
auto_light_level: 0.0    # -, automatic light control: each frame sets the next one's light so the brightest 5% of the view lie at or below this fraction of full scale, as an endoscope dims its light at the wall (ours; 0 = off, as the authors' Unity camera)
auto_light_min: 0.001    # -, the dimmest light it sets, fraction of the configured light: a wall 0.5 mm from the lens is lit 500 times as strongly as at 25 mm (ours)
